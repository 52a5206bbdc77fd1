// A scenario file's text before yaml-cpp reads it (UTF-8, control characters, line ends, nesting, quotes), and yaml-cpp's syntax errors in plain words.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "tools/scenario/scenario_error.h"
#include "tools/scenario/yaml_reader.h"

namespace ftasim::scenario {

// Lists and maps inside each other: a scenario needs 6 (initial, a body, its waypoints, one
// waypoint, its position_m under the top-level map). yaml-cpp stops at about 500 with "bad
// file"; a limit far below that gives a clear message at the place that goes too deep.
inline constexpr int kMaxNestingLevels = 64;

// Places in a text as an editor shows them: 1-based lines (split at LF) and 1-based columns
// that count characters, not bytes (a UTF-8 character is one column; a byte-order mark at the
// start of the file is none).
class TextPlaces {
 public:
  explicit TextPlaces(std::string_view text);
  Place at(std::size_t offset) const;  // of a byte offset into the text
  // The character column of a byte column (both 1-based) on a 1-based line; yaml-cpp's marks
  // count bytes, after the byte-order mark on line 1.
  int character_column(int line, int byte_column) const;
  // The byte offset of a 1-based line and byte column (after the byte-order mark on line 1).
  std::size_t offset(int line, int byte_column) const;
  int line_count() const { return static_cast<int>(starts_.size()); }
  // A 1-based line without its line end (LF, or CR LF).
  std::string_view line(int line) const;

 private:
  std::string_view text_;
  std::size_t bom_ = 0;  // 3 when the text starts with a UTF-8 byte-order mark
  std::vector<std::size_t> starts_;  // byte offset of each line's start
};

// Refuses, with its line and column, text that a scenario file may not hold, before yaml-cpp
// reads it (yaml-cpp would read on and give a misleading message, or none):
// - a UTF-16 or UTF-32 byte-order mark, and any byte that is not part of valid UTF-8
//   (yaml-cpp would pass it on, and the run's JSON outputs fail on it);
// - NUL and the other control characters (C0, DEL, C1) but tab, LF and CR (yaml-cpp stops
//   reading at a NUL without a word);
// - CR line ends without LF (yaml-cpp reads a CR-only file as one line);
// - nesting deeper than kMaxNestingLevels (yaml-cpp's "bad file");
// - a quoted string that is never closed (yaml-cpp takes the rest of the file into it).
// A UTF-8 byte-order mark at the start is accepted (yaml-cpp skips it).
void check_scenario_text(std::string_view text, const std::string& file);

// yaml-cpp's syntax error `e` while reading `text` (checked by check_scenario_text first), in
// project words at its line and character column: what the message usually means in a
// scenario file, and where it can, the key or line above that the problem belongs to.
ScenarioError yaml_syntax_error(const YAML::Exception& e, std::string_view text, const std::string& file);

}  // namespace ftasim::scenario
