// StepExecutor: the arena, its helper tasks and the chunked jobs they share with the calling thread.
#include "engine/step_executor.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include <immintrin.h>

#include <oneapi/tbb/info.h>

#include "engine/demand.h"

namespace ftasim::engine {

StepExecutor::StepExecutor(int threads) : threads_(threads) {
  FTASIM_DEMAND(threads >= 1, "a simulation runs on at least one thread");
  jobs_ = std::make_shared<Jobs>(threads_);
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

StepExecutor::~StepExecutor() {
  // Helpers spinning, or enqueued and not yet started, see this and return; they hold `jobs_`.
  jobs_->stopping.store(true, std::memory_order_release);
}

void StepExecutor::ensure_helpers() {
  // One helper per thread besides the caller's; the arena's workers run them.
  Jobs& j = *jobs_;
  for (int have = j.helpers.load(std::memory_order_acquire); have < threads_ - 1;
       have = j.helpers.load(std::memory_order_acquire)) {
    if (!j.helpers.compare_exchange_weak(have, have + 1, std::memory_order_acq_rel)) continue;
    const unsigned slot = static_cast<unsigned>(have) + 1;
    arena_->enqueue([jobs = jobs_, slot] { jobs->helper(slot); });
  }
}

namespace {
// A range's word: sequence, front, back.
constexpr std::uint64_t range_word(std::uint32_t seq, std::size_t front, std::size_t back) {
  return (static_cast<std::uint64_t>(seq) << 32) | (static_cast<std::uint64_t>(front) << 16) | static_cast<std::uint64_t>(back);
}
}  // namespace

void StepExecutor::Jobs::work_on(std::uint32_t seq, unsigned slot) {
  bool ran = false;
  // Its own range from the front, then the others' (the next ones first) from their back.
  for (unsigned k = 0; k < slots; ++k) {
    const unsigned owner = (slot + k) % slots;
    std::atomic<std::uint64_t>& range = ranges[owner].v;
    std::uint64_t r = range.load(std::memory_order_acquire);
    for (;;) {
      if (static_cast<std::uint32_t>(r >> 32) != seq) return;  // another job now: this one is done
      const std::size_t front = static_cast<std::size_t>((r >> 16) & 0xffffu), back = static_cast<std::size_t>(r & 0xffffu);
      if (front >= back) break;  // all taken
      const std::size_t c = k == 0 ? front : back - 1;
      const std::uint64_t taken = k == 0 ? range_word(seq, front + 1, back) : range_word(seq, front, back - 1);
      if (!range.compare_exchange_weak(r, taken, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
      if (!ran) seen.fetch_or(std::uint64_t{1} << (slot & 63u), std::memory_order_relaxed);
      ran = true;
      const std::size_t begin = c * chunk;
      run(fn, begin, std::min(n, begin + chunk));
      done.fetch_add(1, std::memory_order_acq_rel);
      r = range.load(std::memory_order_acquire);
    }
  }
}

void StepExecutor::Jobs::helper(unsigned slot) {
  std::uint32_t last = ~std::uint32_t{0};  // none yet: the job in force when it starts comes first
  auto idle_since = std::chrono::steady_clock::now();
  for (unsigned spins = 0; !stopping.load(std::memory_order_acquire);) {
    const std::uint32_t seq = static_cast<std::uint32_t>(ticket.load(std::memory_order_acquire) >> 32);
    if (seq != last) {
      last = seq;
      work_on(seq, slot);
      idle_since = std::chrono::steady_clock::now();
      spins = 0;
      continue;
    }
    _mm_pause();
    // The clock only now and then: a read costs about as much as the pauses between.
    if (++spins % 256 == 0 && std::chrono::steady_clock::now() - idle_since > kHelperIdle) break;
  }
  helpers.fetch_sub(1, std::memory_order_acq_rel);
}

int StepExecutor::run_job(std::size_t n, std::size_t grain, void* fn, ChunkFn run) {
  Jobs& j = *jobs_;
  // Chunks of at least `grain`, about four per thread (a late helper still finds some).
  const std::size_t target = static_cast<std::size_t>(4 * threads_);
  j.chunk = std::max(grain, (n + target - 1) / target);
  const std::size_t chunks = (n + j.chunk - 1) / j.chunk;  // at most 4 x 256 threads: fits 16 bits
  j.n = n;
  j.fn = fn;
  j.run = run;
  j.done.store(0, std::memory_order_relaxed);
  j.seen.store(0, std::memory_order_relaxed);
  const std::uint32_t seq = static_cast<std::uint32_t>(j.ticket.load(std::memory_order_relaxed) >> 32) + 1;
  // Thread s owns chunks [s chunks / T, (s + 1) chunks / T): the same bodies every step.
  const auto threads = static_cast<std::size_t>(threads_);
  for (std::size_t s = 0; s < threads; ++s)
    j.ranges[s].v.store(range_word(seq, s * chunks / threads, (s + 1) * chunks / threads), std::memory_order_relaxed);
  // Publishes the job (release: its fields and ranges are seen by whoever reads the ticket).
  j.ticket.store((static_cast<std::uint64_t>(seq) << 32) | static_cast<std::uint64_t>(chunks), std::memory_order_release);
  ensure_helpers();
  j.work_on(seq, 0);
  while (j.done.load(std::memory_order_acquire) < chunks) _mm_pause();
  return std::popcount(j.seen.load(std::memory_order_relaxed));
}

}  // namespace ftasim::engine
