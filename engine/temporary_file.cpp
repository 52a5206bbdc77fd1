// Temporaries of outputs: naming, ownership locks, and the removal of stale ones.
#include "engine/temporary_file.h"

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace ftasim::engine {

namespace fs = std::filesystem;

namespace {

// "<name>.tmp.<digits>" with <name> one of the targets: the name, else "".
bool is_temporary_of(const std::string& entry, const std::vector<std::string>& targets) {
  const std::size_t at = entry.rfind(".tmp.");
  if (at == std::string::npos || at + 5 == entry.size()) return false;
  if (!std::all_of(entry.begin() + static_cast<std::ptrdiff_t>(at + 5), entry.end(),
                   [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  return std::find(targets.begin(), targets.end(), entry.substr(0, at)) != targets.end();
}

}  // namespace

std::string temporary_path_for(const std::string& target) { return target + ".tmp." + std::to_string(::getpid()); }

void own_temporary(int fd, const std::string& path) {
  // A fresh temporary (its name holds our pid) is never locked by anyone else: wait-free.
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    throw std::system_error(errno, std::generic_category(), path + ": cannot lock the temporary");
  }
}

std::size_t remove_stale_temporaries(const std::string& dir, const std::vector<std::string>& target_names) {
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? "." : dir, ec);
  if (ec) return 0;
  std::vector<fs::path> stale;
  for (const fs::directory_entry& entry : it) {
    const std::string name = entry.path().filename().string();
    if (!is_temporary_of(name, target_names)) continue;
    // O_NOFOLLOW: a link named like a temporary is left alone; O_NONBLOCK: never wait on a FIFO.
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) continue;
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;  // the owner is gone: its lock went with it
    ::close(fd);
    if (free) stale.push_back(entry.path());
  }
  std::size_t removed = 0;
  for (const fs::path& p : stale) {
    std::error_code remove_ec;
    if (fs::remove_all(p, remove_ec) > 0 && !remove_ec) ++removed;
  }
  return removed;
}

}  // namespace ftasim::engine
