// --threads N: the thread count of the stepper's parallel stages, read by one rule for every verb.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ftasim::cli {

inline constexpr int kMaxThreads = 256;

// Decimal digits only, 1 to kMaxThreads; nullopt otherwise (CLI11's own integer parse takes
// "0x10" and "+2" and wraps or clamps large values).
std::optional<int> parse_thread_count(std::string_view text);
// "expected an integer from 1 to 256, got "x"": what follows "--threads: " in the message.
std::string thread_count_error(std::string_view text);
// All cores, as the machine reports them (1 where it does not).
int default_thread_count();

}  // namespace ftasim::cli
