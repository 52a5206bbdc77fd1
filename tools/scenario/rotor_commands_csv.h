// Reading a table of commanded rotor speeds (the CSV named by a scenario's sim.rotor_commands).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "engine/scenario.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::scenario {

// Why a file could not be read: engine::read_regular_file's words, which follow "<file>: "
// ("cannot open file: No such file or directory", "is a FIFO, not a regular file",
// "is a folder, not a file", "is 80.0 MiB, more than the 64.0 MiB a scenario file may be").
struct FileProblem {
  std::string reason;
  // The reason alone, or naming the file inside it for a message about another file (the CSV
  // at the scenario's key): "cannot open file "a.csv": No such file or directory",
  // ""a.csv" is a FIFO, not a regular file".
  std::string words(const std::string& path = "") const;
};

// The whole regular file at `path`, byte for byte, into `text` (left as it was on a problem).
// Anything but a regular file is refused before it is opened (a FIFO would block the open, a
// device such as /dev/zero would be read forever), and so is a file over `max_bytes`
// (engine::kMaxScenarioBytes, engine::kMaxCsvBytes); `what` names the kind of file in that
// message ("a scenario file").
std::optional<FileProblem> read_file_text(const std::string& path, std::string& text, std::uint64_t max_bytes,
                                          const char* what);

// The format (docs/scenarios.md, "Rotor commands"): a header line `t,<name>,...` with the time
// column named t and then exactly `rotors` named columns, one per flat rotor index in order;
// then one data row per command change: t in seconds, >= 0 and strictly increasing, then the
// rotors' speeds in rad/s, each >= 0. Lines whose first non-blank character is # and blank
// lines are skipped anywhere; fields may have spaces or tabs around them; CRLF line ends and a
// UTF-8 byte-order mark are accepted; line ends of CR alone are refused (the whole file would be one
// line). Numbers are read with std::from_chars (no locale).
//
// Every problem is a ScenarioError "<csv_name>:<line>:<column>: <message>" (no key path), the
// column being the 1-based character column where the offending field starts (for a row with
// too few fields: just past its end); "<csv_name>: <message>" for the file as a whole.
// The result has file = written_as, rotors = rotors, and one t_s entry and `rotors` speeds per row.
RotorCommandTable parse_rotor_commands(std::string_view csv_text, const std::string& csv_name,
                                       const std::string& written_as, std::size_t rotors);

// The same from the file at csv_path (named so in messages), read by read_file_text with the
// CSV cap; a file that cannot be read is "<csv_path>: <FileProblem::words()>".
RotorCommandTable read_rotor_commands(const std::string& csv_path, const std::string& written_as,
                                      std::size_t rotors);

}  // namespace ftasim::scenario
