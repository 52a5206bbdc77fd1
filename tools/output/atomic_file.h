// Output files that are never half-written: each is written beside its target and renamed into place.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ftasim::output {

// Writes every (path, contents) pair to a temporary file in the same folder, then renames them
// all into place; on any failure nothing is renamed, the temporaries are removed, and it throws
// std::runtime_error naming the path. Creates missing parent folders.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace ftasim::output
