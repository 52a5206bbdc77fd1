// Text from files or flags made safe to print (control characters and non-UTF-8 bytes escaped), and UTF-8 validation.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace ftasim::engine {

// `text` with every C0 and C1 control character, DEL and every byte that is not part of valid
// UTF-8 written as an escape (\n, \t, \r, \x1b for a byte, \u009b for a C1 character), the rest
// unchanged: a terminal never sees an escape sequence that came from a scenario's name or a file
// name, and a message stays one line.
std::string printable(std::string_view text);

// The length of the valid UTF-8 prefix of `text` (no overlong forms, no surrogates, nothing past
// U+10FFFF): text.size() when all of it is valid.
std::size_t valid_utf8_prefix(std::string_view text);
inline bool is_valid_utf8(std::string_view text) { return valid_utf8_prefix(text) == text.size(); }

}  // namespace ftasim::engine
