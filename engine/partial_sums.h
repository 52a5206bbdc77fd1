// Lanes: two interleaved partial sums in one SSE2 register, for reductions over thousands of rotors.
#pragma once

#include <cstddef>
#include <cstring>

namespace ftasim::engine {

// A running sum `s += x_i` over a 4096-rotor body is bound by the latency of the floating-point
// add (each add waits for the one before), and the compiler may not reorder it. These loops
// instead keep lane l = (i - begin) mod 2 of every sum in its own element of a two-double vector
// (GCC's vector extension: one SSE2 register on baseline x86-64), two rotors per iteration, and
// add the lanes in a fixed order at the end. The arithmetic per lane is fixed, so the result
// depends on the rotor range only: not on timing or threads (and no fused multiply-add is formed
// on the baseline target). Two lanes, not four: the rotor loop keeps ten sums, and twenty
// registers' worth would spill (measured slower). Written by hand because `omp simd` reductions
// measured three times slower here and Eigen maps over the arrays would not fuse the ten sums
// into one pass.
using Lanes = double __attribute__((vector_size(2 * sizeof(double))));
inline constexpr std::size_t kLanes = 2;

inline Lanes load_lanes(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);  // unaligned load of p[0], p[1]
  return v;
}
inline void store_lanes(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }
inline double lanes_total(Lanes v) { return v[0] + v[1]; }

// Calls block(i) for each full block of kLanes starting at i = begin, begin + kLanes, ..., then
// tail(i, lane) one by one for the rest.
// Always inlined: as a call of its own (GCC declines to inline it into advance_sums) the lambdas'
// sums go through memory, measured 25 % slower.
template <class Block, class Tail>
[[gnu::always_inline]] inline void for_each_block(std::size_t begin, std::size_t end, Block&& block, Tail&& tail) {
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) block(i);
  for (std::size_t l = 0; i < end; ++i, ++l) tail(i, l);
}

}  // namespace ftasim::engine
