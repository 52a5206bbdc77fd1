// Checking an output folder before anything is computed: one clear reason instead of a filesystem error at the end.
#pragma once

#include <optional>
#include <string>

namespace ftasim::output {

// Why `dir` cannot take a run's outputs, in words that follow "<dir>: ", or nothing when it can:
// it is a folder ftasim may write in, or it does not exist yet and its nearest existing parent
// is one (the folders are made when the outputs are written). "" is no folder; a regular file,
// a device such as /dev/null, a FIFO or a socket is not a folder; a folder on a read-only file
// system or without write permission for this user cannot be written.
std::optional<std::string> output_folder_problem(const std::string& dir);

}  // namespace ftasim::output
