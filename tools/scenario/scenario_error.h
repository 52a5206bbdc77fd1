// ScenarioError: a bad scenario file, with the file, line, column and key path where it went wrong.
#pragma once

#include <stdexcept>
#include <string>

namespace ftasim::scenario {

// Thrown for every problem found while reading a scenario file. what() is the one line the
// command line prints: "<file>:<line>:<col>: <path>: <message>", without ":<line>:<col>" when
// the line is unknown (0) and without "<path>: " for a problem with the file as a whole.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file_name, int line_1based, int column_1based, std::string key_path,
                std::string text)
      : std::runtime_error(format(file_name, line_1based, column_1based, key_path, text)),
        file(std::move(file_name)),
        line(line_1based),
        column(column_1based),
        path(std::move(key_path)),
        message(std::move(text)) {}

  std::string file;     // the file as named by the caller
  int line = 0;         // 1-based; 0 when unknown
  int column = 0;       // 1-based; 0 when unknown
  std::string path;     // e.g. "module.rotor.k_thrust_N_per_rad2s2", "initial[2].position_m[1]"; "" for the file
  std::string message;  // what is wrong, without the location

 private:
  static std::string format(const std::string& file, int line, int column, const std::string& path,
                            const std::string& message) {
    // Appended piece by piece: GCC 12 at -O3 gives a false -Wrestrict for "literal" + std::string.
    std::string out = file;
    if (line > 0) {
      out += ':';
      out += std::to_string(line);
      out += ':';
      out += std::to_string(column);
    }
    out += ": ";
    if (!path.empty()) {
      out += path;
      out += ": ";
    }
    out += message;
    return out;
  }
};

}  // namespace ftasim::scenario
