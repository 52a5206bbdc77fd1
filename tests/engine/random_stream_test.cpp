// Tests of engine/random_stream: Philox4x32-10 against Random123's known answers, the stream's documented layout, purposes apart, counts carried.
#include "engine/random_stream.h"

#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

// Random123's kat_vectors for philox4x32_10 (counter, key -> output).
TEST(Philox4x32, MatchesRandom123KnownAnswers) {
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}), (PhiloxCounter{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(philox4x32_10({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu}),
            (PhiloxCounter{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
  EXPECT_EQ(philox4x32_10({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}, {0xa4093822u, 0x299f31d0u}),
            (PhiloxCounter{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
  static_assert(philox4x32_10({0, 0, 0, 0}, {0, 0})[0] == 0x6627e8d5u, "usable at compile time");
}

// The documented layout: draw n is half of block n / 2 at counter (n / 2, purpose), key = seed.
TEST(RandomStream, DrawsAreTheDocumentedWordsOfTheCounterSequence) {
  const std::uint64_t seed = 0x0123456789abcdefull;
  RandomStream s(seed, RandomPurpose::Faults);
  for (std::uint64_t n = 0; n < 6; ++n) {
    const std::uint64_t block = n / 2;
    const PhiloxCounter x = philox4x32_10({static_cast<std::uint32_t>(block), 0u, 1u, 0u}, {0x89abcdefu, 0x01234567u});
    const std::uint64_t expected = n % 2 == 0 ? (std::uint64_t{x[0]} | std::uint64_t{x[1]} << 32)
                                              : (std::uint64_t{x[2]} | std::uint64_t{x[3]} << 32);
    EXPECT_EQ(s.next_u64(), expected) << n;
  }
  EXPECT_EQ(s.draws(), 6u);
}

TEST(RandomStream, ACountCarriedContinuesTheSequenceAndAnotherSeedChangesIt) {
  RandomStream whole(7, RandomPurpose::Faults);
  std::vector<std::uint64_t> first;
  for (int i = 0; i < 10; ++i) first.push_back(whole.next_u64());
  RandomStream resumed(7, RandomPurpose::Faults, 5);
  for (int i = 5; i < 10; ++i) EXPECT_EQ(resumed.next_u64(), first[static_cast<std::size_t>(i)]);
  RandomStream reseeded(8, RandomPurpose::Faults, 5);
  int same = 0;
  for (int i = 5; i < 10; ++i) same += reseeded.next_u64() == first[static_cast<std::size_t>(i)];
  EXPECT_EQ(same, 0);
}

TEST(RandomStream, PurposesAreSeparateStreams) {
  RandomStream faults(7, RandomPurpose::Faults), other(7, static_cast<RandomPurpose>(2));
  std::set<std::uint64_t> a, b;
  for (int i = 0; i < 100; ++i) {
    a.insert(faults.next_u64());
    b.insert(other.next_u64());
  }
  for (const std::uint64_t x : a) EXPECT_EQ(b.count(x), 0u);
}

TEST(RandomStream, UniformAndBelowStayInRangeAndCoverIt) {
  RandomStream s(1, RandomPurpose::Faults);
  std::vector<int> counts(7, 0);
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < 70000; ++i) {
    const std::uint64_t k = s.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
    const double u = s.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  // 10000 expected per value: 5 standard deviations is 500.
  for (const int c : counts) EXPECT_NEAR(c, 10000, 500);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1.0 - 1e-3);
  EXPECT_EQ(RandomStream(3, RandomPurpose::Faults).below(1), 0u);
  const double x = RandomStream(3, RandomPurpose::Faults).uniform(2.0, 5.0);
  EXPECT_GE(x, 2.0);
  EXPECT_LE(x, 5.0);
}

}  // namespace
}  // namespace ftasim::engine
