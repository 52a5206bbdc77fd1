// StepExecutor: the stages' parallel loops on a TBB arena of a fixed thread count (inline on one thread).
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

namespace ftasim::engine {

// Every loop hands out disjoint indices and its callers write disjoint slots, reducing afterwards
// in a fixed order: so a result never depends on which thread did what, nor on how many there
// were (the determinism contract; tests/engine/thread_identity_test.cpp). With one thread the
// loops run inline, without TBB, so that a single-threaded run pays nothing for this.
class StepExecutor {
 public:
  // threads >= 1; more than one makes a task arena of exactly that many.
  explicit StepExecutor(int threads);
  int threads() const { return threads_; }

  // f(i) for i in [0, n), at least `grain` consecutive indices per task. Returns how many
  // different threads ran some of them (1 when run inline).
  template <class F>
  int for_each(std::size_t n, std::size_t grain, F&& f) {
    if (threads_ == 1 || n <= grain) {
      for (std::size_t i = 0; i < n; ++i) f(i);
      return 1;
    }
    std::atomic<std::uint64_t> seen{0};
    arena_->execute([&] {
      oneapi::tbb::parallel_for(
          oneapi::tbb::blocked_range<std::size_t>(0, n, grain),
          [&](const oneapi::tbb::blocked_range<std::size_t>& r) {
            const int slot = oneapi::tbb::this_task_arena::current_thread_index();
            seen.fetch_or(std::uint64_t{1} << (static_cast<unsigned>(slot) & 63u), std::memory_order_relaxed);
            for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
          },
          oneapi::tbb::auto_partitioner());
    });
    return std::popcount(seen.load(std::memory_order_relaxed));
  }

 private:
  int threads_;
  std::unique_ptr<oneapi::tbb::global_control> allow_;  // more threads than cores, when asked
  std::unique_ptr<oneapi::tbb::task_arena> arena_;
};

}  // namespace ftasim::engine
