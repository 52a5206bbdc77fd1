// Tests of engine/step_executor: every index once, inline on one thread, shared by two when the work is worth it.
#include "engine/step_executor.h"

#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

TEST(StepExecutor, EveryIndexRunsExactlyOnceForAnyThreadCount) {
  for (const int threads : {1, 2, 3}) {
    StepExecutor ex(threads);
    EXPECT_EQ(ex.threads(), threads);
    for (const std::size_t n : {0u, 1u, 7u, 64u, 1000u}) {
      std::vector<int> hits(n, 0);
      const int used = ex.for_each(n, 4, [&](std::size_t i) { ++hits[i]; });  // disjoint slots: no race
      EXPECT_GE(used, 1);
      EXPECT_LE(used, threads);
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << threads << " threads, n " << n << ", i " << i;
    }
  }
}

TEST(StepExecutor, OneThreadRunsInlineInOrder) {
  StepExecutor ex(1);
  std::vector<std::size_t> order;
  const std::thread::id me = std::this_thread::get_id();
  bool elsewhere = false;
  EXPECT_EQ(ex.for_each(100, 1, [&](std::size_t i) {
    order.push_back(i);
    elsewhere = elsewhere || std::this_thread::get_id() != me;
  }), 1);
  ASSERT_EQ(order.size(), 100u);
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  EXPECT_FALSE(elsewhere);
}

TEST(StepExecutor, TwoThreadsShareWorkThatIsWorthSharing) {
  // Four tasks of 5 ms: a worker that was asleep wakes up long before the master could do them
  // all. A few tries, for a machine loaded by other tests.
  StepExecutor ex(2);
  int best = 0;
  for (int attempt = 0; attempt < 5 && best < 2; ++attempt)
    best = std::max(best, ex.for_each(4, 1, [](std::size_t) { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }));
  EXPECT_EQ(best, 2);
}

TEST(StepExecutorDeathTest, ZeroThreadsIsABrokenInvariant) {
  EXPECT_DEATH(StepExecutor(0), "broken invariant: a simulation runs on at least one thread");
}

}  // namespace
}  // namespace ftasim::engine
