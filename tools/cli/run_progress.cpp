// RunProgress: simulated time, real-time factor and time left, redrawn in place every few seconds.
#include "tools/cli/run_progress.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <unistd.h>

namespace ftasim::cli {

namespace {

std::string clock_text(double s) {
  const auto whole = static_cast<long long>(std::llround(std::max(0.0, s)));
  if (whole >= 3600) return fmt::format("{}:{:02}:{:02}", whole / 3600, whole / 60 % 60, whole % 60);
  return fmt::format("{}:{:02}", whole / 60, whole % 60);
}

}  // namespace

RunProgress::RunProgress(double duration_s, std::FILE* out)
    : RunProgress(duration_s, out, ::isatty(::fileno(out)) == 1, Clock::now()) {}

RunProgress::RunProgress(double duration_s, std::FILE* out, bool enabled, Clock::time_point start)
    : duration_s_(duration_s),
      out_(out),
      enabled_(enabled),
      start_(start),
      next_(start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kIntervalS))) {}

std::string RunProgress::text(double sim_time_s, double duration_s, double wall_s) {
  const double fraction = duration_s > 0 ? std::clamp(sim_time_s / duration_s, 0.0, 1.0) : 1.0;
  const double factor = wall_s > 0 ? sim_time_s / wall_s : 0.0;
  std::string line = fmt::format("  t {:.1f} of {} s ({:.0f} %), {:.2g}x real time", sim_time_s, duration_s,
                                 100 * fraction, factor);
  if (factor > 0) line += ", " + clock_text((duration_s - sim_time_s) / factor) + " left";
  return line;
}

void RunProgress::update_at(double sim_time_s, Clock::time_point now) {
  if (!enabled_ || now < next_) return;
  next_ = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kIntervalS));
  const double wall_s = std::chrono::duration<double>(now - start_).count();
  // Carriage return and erase-line: the line is redrawn in place, never scrolls.
  std::fprintf(out_, "\r\x1b[K%s", text(sim_time_s, duration_s_, wall_s).c_str());
  std::fflush(out_);
  shown_ = true;
}

void RunProgress::clear() {
  if (!shown_) return;
  std::fputs("\r\x1b[K", out_);
  std::fflush(out_);
  shown_ = false;
}

}  // namespace ftasim::cli
