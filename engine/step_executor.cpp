// StepExecutor: making the arena.
#include "engine/step_executor.h"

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
    arena_->initialize();  // the workers start now, not inside the first step
  }
}

}  // namespace ftasim::engine
