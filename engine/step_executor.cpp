// StepExecutor: making the arena.
#include "engine/step_executor.h"

#include <chrono>

#include <oneapi/tbb/info.h>

#include "engine/demand.h"

namespace ftasim::engine {

StepExecutor::StepExecutor(int threads) : threads_(threads) {
  FTASIM_DEMAND(threads >= 1, "a simulation runs on at least one thread");
  if (threads_ > 1) {
    // TBB caps its workers at the core count (and says so on stderr); a run asked for more
    // threads than cores (oversubscribed, for tests and studies) gets them.
    if (threads_ > oneapi::tbb::info::default_concurrency())
      allow_ = std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                             static_cast<std::size_t>(threads_));
    arena_ = std::make_unique<oneapi::tbb::task_arena>(threads_);
    arena_->initialize();
    // The workers start now, not inside the first step: TBB creates a worker thread (and its
    // scheduler state) at the first task it is needed for, which allocates. Short tasks until
    // every thread has taken part, for at most about a second on a machine too loaded to give one.
    const auto started = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - started < std::chrono::seconds(1)) {
      const int used = for_each(static_cast<std::size_t>(8 * threads_), 1, [](std::size_t) {
        const auto t0 = std::chrono::steady_clock::now();
        while (std::chrono::steady_clock::now() - t0 < std::chrono::microseconds(50)) {
        }
      });
      if (used == threads_) break;
    }
  }
}

}  // namespace ftasim::engine
