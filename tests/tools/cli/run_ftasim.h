// Test helpers shared by the command-line tests: run the built ftasim binary and read what it wrote.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "tests/scratch_folder.h"

namespace ftasim::testing {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// A fresh, empty folder under the system's temporary folder, unique to this process.
inline std::filesystem::path scratch(const std::string& name) { return scratch_folder("cli", name); }

inline std::string slurp(const std::filesystem::path& p) { return file_contents(p); }

// Runs the built binary from the source folder (scenario paths are relative to it), capturing
// stdout and stderr apart; `env` (e.g. "NAME=value") is set for that one run.
inline Result run_ftasim(const std::string& args, const std::string& env = "") {
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() / ("ftasim_cli_stderr_" + std::to_string(::getpid()));
  const std::string cmd =
      "cd '" FTASIM_SOURCE_DIR "' && " + env + " '" FTASIM_BINARY "' " + args + " 2>'" + err_file.string() + "'";
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  std::filesystem::remove(err_file);
  return r;
}

inline int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace ftasim::testing
