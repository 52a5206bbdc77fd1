// --threads: parsing and the default.
#include "tools/cli/thread_count.h"

#include <algorithm>
#include <thread>

#include <fmt/core.h>

namespace ftasim::cli {

std::optional<int> parse_thread_count(std::string_view text) {
  if (text.empty() || text.size() > 4) return std::nullopt;
  int n = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    n = 10 * n + (c - '0');
  }
  if (n < 1 || n > kMaxThreads) return std::nullopt;
  return n;
}

std::string thread_count_error(std::string_view text) {
  return fmt::format("expected an integer from 1 to {}, got \"{}\"", kMaxThreads, text);
}

int default_thread_count() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace ftasim::cli
