// Per-stage wall-clock counters of the step, for `ftasim run --profile` (profile.json only, never the run's other outputs).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <string_view>

namespace ftasim::engine {

// Rotors: the motor lag and the rotor and drag loads, in one pass over each body's rotors.
// Dock: the latch pairs (capture, release, latch) and the merges, between two steps.
// Record: the step's events and frame written to the outputs, timed by `ftasim run` around its recorder.
enum class Stage { Sense, Guide, Control, Rotors, Integrate, Monitor, Dock, Record, Count };

constexpr std::array<std::string_view, static_cast<std::size_t>(Stage::Count)> kStageNames = {
    "sense", "guide", "control", "rotors", "integrate", "monitor", "dock", "record"};

class StageProfile {
 public:
  using Clock = std::chrono::steady_clock;
  void add(Stage s, Clock::duration d) {
    ns_[static_cast<std::size_t>(s)] += std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
    ++calls_[static_cast<std::size_t>(s)];
  }
  // Another profile's counts, stage by stage (the recording, timed outside the simulation).
  void add(const StageProfile& o) {
    for (std::size_t i = 0; i < ns_.size(); ++i) {
      ns_[i] += o.ns_[i];
      calls_[i] += o.calls_[i];
      threads_[i] = std::max(threads_[i], o.threads_[i]);
    }
  }
  // A parallel loop of the stage ran on `threads` threads: the stage's figure is the most seen.
  void note_threads(Stage s, int threads) {
    int& t = threads_[static_cast<std::size_t>(s)];
    if (threads > t) t = threads;
  }
  // The most threads any call of the stage ran on (1 for a stage that ran only inline or not at all).
  int threads(Stage s) const { return std::max(1, threads_[static_cast<std::size_t>(s)]); }
  std::int64_t total_ns(Stage s) const { return ns_[static_cast<std::size_t>(s)]; }
  std::int64_t calls(Stage s) const { return calls_[static_cast<std::size_t>(s)]; }

 private:
  std::array<std::int64_t, static_cast<std::size_t>(Stage::Count)> ns_{};
  std::array<std::int64_t, static_cast<std::size_t>(Stage::Count)> calls_{};
  std::array<int, static_cast<std::size_t>(Stage::Count)> threads_{};
};

// Times one stage for as long as it lives.
class StageTimer {
 public:
  StageTimer(StageProfile& p, Stage s) : p_(p), s_(s), start_(StageProfile::Clock::now()) {}
  ~StageTimer() { p_.add(s_, StageProfile::Clock::now() - start_); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  StageProfile& p_;
  Stage s_;
  StageProfile::Clock::time_point start_;
};

}  // namespace ftasim::engine
