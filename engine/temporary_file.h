// Temporaries of outputs: "<target>.tmp.<pid>", locked by their writer while it lives, so that a later run can tell stale ones.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ftasim::engine {

// The temporary a target is written to before it is renamed into place: "<target>.tmp.<pid>".
std::string temporary_path_for(const std::string& target);

// Marks the open temporary `fd` (a file or a folder) as owned by this process for as long as
// the descriptor stays open: an exclusive flock, which the kernel releases however the process
// ends (SIGKILL included). Throws std::system_error "<path>: cannot lock the temporary: <reason>"
// when it cannot (its code is the errno). Outputs make and own their temporaries through
// AtomicOutput (engine/atomic_output.h), which calls this.
void own_temporary(int fd, const std::string& path);

// Removes, in folder `dir`, the temporaries "<name>.tmp.<digits>" of the given target names
// (plain names, no folder) that no live process owns: what a killed run or render left behind.
// A temporary without a lock (written by something else than a live ftasim) is stale too. Files
// and folders alike (a folder with everything in it). Returns how many were removed; problems
// reading `dir` are ignored (the run that follows reports them).
std::size_t remove_stale_temporaries(const std::string& dir, const std::vector<std::string>& target_names);

}  // namespace ftasim::engine
