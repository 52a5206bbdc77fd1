// RandomStream: the simulator's one random generator, Philox4x32-10 (counter-based), one stream per purpose keyed by the run's seed.
#pragma once

#include <array>
#include <cstdint>

namespace ftasim::engine {

// Philox4x32 with 10 rounds (Salmon, Moraes, Dror and Shaw, "Parallel random numbers: as easy as
// 1, 2, 3", SC'11; the Random123 library's philox4x32_10): a bijection of a 128-bit counter under
// a 64-bit key. Written here rather than taken from a library because Debian has no packaged
// Random123 and the standard library has no counter-based engine before C++26; the function is
// twenty lines and is checked against Random123's published known-answer vectors
// (tests/engine/random_stream_test.cpp).
using PhiloxCounter = std::array<std::uint32_t, 4>;
using PhiloxKey = std::array<std::uint32_t, 2>;

constexpr PhiloxCounter philox4x32_10(PhiloxCounter c, PhiloxKey k) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;  // the round multipliers
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;  // the key schedule's Weyl increments
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += kW0;
      k[1] += kW1;
    }
    const std::uint64_t p0 = std::uint64_t{kM0} * c[0], p1 = std::uint64_t{kM1} * c[2];
    c = {static_cast<std::uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<std::uint32_t>(p1),
         static_cast<std::uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<std::uint32_t>(p0)};
  }
  return c;
}

// What a stream's draws are for: each purpose has a stream of its own, so that a draw added for
// one purpose never changes another's. The values are part of the documented generator
// (docs/architecture.md): never renumber one.
enum class RandomPurpose : std::uint32_t {
  Faults = 1,    // rotor-fault times and rotors (scenario `faults`)
  Planning = 2,  // the seed of each OMPL query of a self-assembly plan, in the plan's order
  Scatter = 3,   // the modules a `scatter:` places: positions, then heading, module by module
  BatchRun = 4,  // a batch's run seeds: run i's seed is draw i under the batch's seed (tools/batch/batch_sampling.h)
  BatchSample = 5,  // a batch run's sampled values, under the run's seed, in the order the batch file lists them
};

// Draw n of purpose p under seed s is the n-th 64-bit word of the sequence
//   philox4x32_10(counter = (n / 2 low 32 bits, n / 2 high 32 bits, p, 0),
//                 key = (s low 32 bits, s high 32 bits)),
// word (x0 | x1 << 32) for even n and (x2 | x3 << 32) for odd n. The stream's whole state is
// its draw count (the State's); a stream continued under another seed keeps its count, so its
// later draws are the new seed's.
class RandomStream {
 public:
  constexpr RandomStream(std::uint64_t seed, RandomPurpose purpose, std::uint64_t draws = 0)
      : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)},
        purpose_(static_cast<std::uint32_t>(purpose)),
        draws_(draws) {}

  constexpr std::uint64_t next_u64() {
    const std::uint64_t block = draws_ / 2;
    const PhiloxCounter x = philox4x32_10(
        {static_cast<std::uint32_t>(block), static_cast<std::uint32_t>(block >> 32), purpose_, 0u}, key_);
    const bool odd = (draws_++ & 1u) != 0;
    return odd ? (std::uint64_t{x[2]} | std::uint64_t{x[3]} << 32) : (std::uint64_t{x[0]} | std::uint64_t{x[1]} << 32);
  }
  // Uniform on [0, 1): the top 53 bits of one draw.
  constexpr double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform on [lo, hi] (lo <= hi), from one draw.
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform on {0, ..., n - 1} (n >= 1), exactly: the 2^64 mod n smallest words are drawn
  // again (almost never), so that the ones kept are a whole multiple of n.
  constexpr std::uint64_t below(std::uint64_t n) {
    const std::uint64_t rejected = (0 - n) % n;  // 2^64 mod n
    for (;;) {
      const std::uint64_t x = next_u64();
      if (x >= rejected) return x % n;
    }
  }
  constexpr std::uint64_t draws() const { return draws_; }

 private:
  PhiloxKey key_;
  std::uint32_t purpose_;
  std::uint64_t draws_;
};

}  // namespace ftasim::engine
