// Micro-benchmark of StepExecutor's fork-join: what a parallel stage pays to split, after the serial work between stages.
#include <chrono>

#include <benchmark/benchmark.h>

#include "engine/step_executor.h"

namespace {

using Clock = std::chrono::steady_clock;

void spin_us(int us) {
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < std::chrono::microseconds(us)) {
  }
}

// An empty two-task loop after `gap` us of serial work on the stepping thread (Bullet's step,
// the serial stages): a worker that has gone to sleep in the gap must be woken. Manual timing:
// only the loop is counted, and the counter `both` says how often the worker took its task.
void BM_EmptyLoopAfterSerialGap(benchmark::State& state) {
  ftasim::engine::StepExecutor executor(2);
  const int gap_us = static_cast<int>(state.range(0));
  double both = 0;
  for (auto _ : state) {
    spin_us(gap_us);
    const auto t0 = Clock::now();
    both += executor.for_each(2, 1, [](std::size_t) {}) == 2 ? 1 : 0;
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  state.counters["both_threads"] = benchmark::Counter(both, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_EmptyLoopAfterSerialGap)->Arg(0)->Arg(50)->Arg(500)->UseManualTime();

// A loop of `work` us in 4 tasks after 500 us of serial work: the stage's wall time on two
// threads against the serial `work` (the level-5 body's rotor blocks are 4 x about 4 us).
void BM_SplitWorkAfterSerialGap(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int work_us = static_cast<int>(state.range(1));
  ftasim::engine::StepExecutor executor(threads);
  for (auto _ : state) {
    spin_us(500);
    const auto t0 = Clock::now();
    executor.for_each(4, 1, [&](std::size_t) { spin_us(work_us / 4); });
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
}
BENCHMARK(BM_SplitWorkAfterSerialGap)->Args({1, 16})->Args({2, 16})->Args({1, 200})->Args({2, 200})->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
