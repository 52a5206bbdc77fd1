// Reading a table of commanded rotor speeds (the CSV named by a scenario's sim.rotor_commands).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "engine/scenario.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::scenario {

// Why a file could not be read: the step that failed ("open" or "read") and the errno.
struct FileProblem {
  const char* step = "open";
  int error = 0;
  // "cannot open file: No such file or directory", or with the path: "cannot open file "a.csv": ..."
  std::string words(const std::string& path = "") const;
};

// The whole file at `path`, byte for byte, into `text`; the problem when it cannot (a folder
// cannot be opened: EISDIR).
std::optional<FileProblem> read_file_text(const std::string& path, std::string& text);

// The format (docs/scenarios.md, "Rotor commands"): a header line `t,<name>,...` with the time
// column named t and then exactly `rotors` named columns, one per flat rotor index in order;
// then one data row per command change: t in seconds, >= 0 and strictly increasing, then the
// rotors' speeds in rad/s, each >= 0. Lines whose first non-blank character is # and blank
// lines are skipped anywhere; fields may have spaces or tabs around them; CRLF line ends and a
// UTF-8 byte-order mark are accepted. Numbers are read with std::from_chars (no locale).
//
// Every problem is a ScenarioError "<csv_name>:<line>:<column>: <message>" (no key path), the
// column being the 1-based character column where the offending field starts (for a row with
// too few fields: just past its end); "<csv_name>: <message>" for the file as a whole.
// The result has file = written_as, rotors = rotors, and one t_s entry and `rotors` speeds per row.
RotorCommandTable parse_rotor_commands(std::string_view csv_text, const std::string& csv_name,
                                       const std::string& written_as, std::size_t rotors);

// The same from the file at csv_path (named so in messages); a file that cannot be read is
// "<csv_path>: cannot open file: <reason>".
RotorCommandTable read_rotor_commands(const std::string& csv_path, const std::string& written_as,
                                      std::size_t rotors);

}  // namespace ftasim::scenario
