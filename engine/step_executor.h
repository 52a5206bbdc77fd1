// StepExecutor: the stages' parallel loops on a TBB arena of a fixed thread count (inline on one thread).
#pragma once

#include <atomic>
#include <chrono>
#include <type_traits>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

namespace ftasim::engine {

// Every loop hands out disjoint indices and its callers write disjoint slots, reducing afterwards
// in a fixed order: so a result never depends on which thread did what, nor on how many there
// were (the determinism contract; tests/tools/scenario/thread_identity_test.cpp). With one thread
// the loops run inline, without TBB, so that a single-threaded run pays nothing for this.
//
// The fork-join is ftasim's own, on threads of a TBB arena: TBB's parallel_for after a serial
// phase as long as Bullet's step (0.3 to 0.5 ms for 1024 bodies) finds its workers asleep and
// pays about 20 us to wake one (tools/bench/fork_join_bench), more than a light stage's work.
// Here each loop is a job of chunks that the calling thread and helper tasks take by atomic
// claims, each thread its own range of them first; a helper (a task enqueued in the arena, so on one of its worker threads) spins between
// jobs, pausing, and returns to TBB after kHelperIdle without one, so a simulation that is not
// stepping holds no core. While stepping, the helpers stay awake across Bullet's serial step.
class StepExecutor {
 public:
  // threads >= 1; more than one makes a task arena of exactly that many.
  explicit StepExecutor(int threads);
  ~StepExecutor();
  StepExecutor(const StepExecutor&) = delete;
  StepExecutor& operator=(const StepExecutor&) = delete;
  int threads() const { return threads_; }

  // f(i) for i in [0, n), at least `grain` consecutive indices per task. Returns how many
  // different threads ran some of them (1 when run inline).
  template <class F>
  int for_each(std::size_t n, std::size_t grain, F&& f) {
    if (threads_ == 1 || n <= grain) {
      for (std::size_t i = 0; i < n; ++i) f(i);
      return 1;
    }
    using Fn = std::remove_reference_t<F>;
    return run_job(n, grain, const_cast<void*>(static_cast<const void*>(&f)), [](void* fn, std::size_t begin, std::size_t end) {
      Fn& g = *static_cast<Fn*>(fn);
      for (std::size_t i = begin; i != end; ++i) g(i);
    });
  }

  // A helper without a job for this long goes back to TBB: longer than the serial work between
  // two parallel stages of a step (Bullet's step for 4096 bodies, the recording of a frame).
  static constexpr std::chrono::microseconds kHelperIdle{2000};

 private:
  using ChunkFn = void (*)(void*, std::size_t, std::size_t);
  int run_job(std::size_t n, std::size_t grain, void* fn, ChunkFn run);

  // What the calling thread and the helpers share. Held by the helpers too (shared_ptr), so that
  // a helper TBB starts after the executor is gone finds `stopping` set and returns at once.
  struct Jobs {
    explicit Jobs(int threads) : ranges(new Range[static_cast<std::size_t>(threads)]), slots(static_cast<unsigned>(threads)) {}
    // The job in force: written by the calling thread before its ticket is published, unchanged
    // until every chunk of it is done, and read by a helper only once it holds a chunk of it.
    void* fn = nullptr;
    ChunkFn run = nullptr;
    std::size_t n = 0, chunk = 1;
    // The job's sequence number (bits 32..63) and its chunk count (0..31): a new job for the
    // helpers to look for.
    alignas(64) std::atomic<std::uint64_t> ticket{0};
    // Each thread's own chunks, a contiguous range that it takes from the front; a thread with
    // none left takes the others' from their back. So a thread works on the same bodies step
    // after step (their flight state, scratch and rotors stay in its cache) unless another
    // falls behind. Each range: the job's sequence (bits 32..63), front (16..31), back (0..15),
    // taken by a compare-exchange of the whole, so a chunk is taken only of the job in force
    // (which the calling thread does not touch until it is done).
    struct alignas(64) Range {
      std::atomic<std::uint64_t> v{0};
    };
    std::unique_ptr<Range[]> ranges;
    unsigned slots;
    alignas(64) std::atomic<std::size_t> done{0};
    alignas(64) std::atomic<std::uint64_t> seen{0};
    std::atomic<int> helpers{0};  // enqueued and not yet returned
    std::atomic<bool> stopping{false};
    // Takes chunks of the job `seq` while it has some, its own first; marks `slot` in `seen`.
    void work_on(std::uint32_t seq, unsigned slot);
    void helper(unsigned slot);
  };
  void ensure_helpers();

  int threads_;
  std::unique_ptr<oneapi::tbb::global_control> allow_;  // more threads than cores, when asked
  std::unique_ptr<oneapi::tbb::task_arena> arena_;
  std::shared_ptr<Jobs> jobs_;
};

}  // namespace ftasim::engine
