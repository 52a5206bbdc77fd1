// RunProgress: the progress line `ftasim run` keeps on stderr while it flies, when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace ftasim::cli {

class RunProgress {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr double kIntervalS = 2.0;  // wall seconds between two updates of the line

  // Shows the line on `out` only when it is a terminal (a log file or a pipe gets nothing extra).
  explicit RunProgress(double duration_s, std::FILE* out = stderr);
  RunProgress(double duration_s, std::FILE* out, bool enabled, Clock::time_point start);
  ~RunProgress() { clear(); }
  RunProgress(const RunProgress&) = delete;
  RunProgress& operator=(const RunProgress&) = delete;

  // Redraws the line when kIntervalS have passed since the last time (cheap otherwise).
  void update(double sim_time_s) { update_at(sim_time_s, Clock::now()); }
  void update_at(double sim_time_s, Clock::time_point now);
  // Erases the line, if one is shown, so that what follows starts on a clean line.
  void clear();

  // "  t 12.5 of 60 s (21 %), 4.2x real time, 0:11 left"
  static std::string text(double sim_time_s, double duration_s, double wall_s);
  bool shown() const { return shown_; }

 private:
  double duration_s_;
  std::FILE* out_;
  bool enabled_;
  bool shown_ = false;
  Clock::time_point start_, next_;
};

}  // namespace ftasim::cli
