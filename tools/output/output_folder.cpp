// Output folder checks: the folder or its nearest existing parent must be a folder this user may write in.
#include "tools/output/output_folder.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <sys/stat.h>
#include <unistd.h>

namespace ftasim::output {

namespace fs = std::filesystem;

namespace {

const char* kind_of(mode_t mode) {
  if (S_ISREG(mode)) return "a file";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a folder";
}

}  // namespace

std::optional<std::string> output_folder_problem(const std::string& dir) {
  if (dir.empty()) return std::string("no output folder named (the name is empty)");
  fs::path p(dir);
  // The nearest part of the path that exists: the folder itself, or the parent it will be made in.
  fs::path existing = p;
  struct stat st {};
  while (::stat(existing.c_str(), &st) != 0) {
    if (errno != ENOENT) return std::string("cannot use it as a folder: ") + std::strerror(errno);
    const fs::path parent = existing.has_relative_path() ? existing.parent_path() : fs::path();
    if (parent.empty() || parent == existing) {
      existing = ".";
      if (::stat(".", &st) != 0) return std::string("cannot use it as a folder: ") + std::strerror(errno);
      break;
    }
    existing = parent;
  }
  const bool is_self = existing == p;
  if (!S_ISDIR(st.st_mode)) {
    if (is_self) return std::string("is ") + kind_of(st.st_mode) + ", not a folder";
    return "cannot be made: " + existing.string() + " is " + kind_of(st.st_mode) + ", not a folder";
  }
  if (::access(existing.c_str(), W_OK | X_OK) != 0) {
    const std::string why = errno == EROFS ? "a read-only file system" : std::strerror(errno);
    if (is_self) return "cannot write in this folder: " + why;
    return "cannot be made in " + existing.string() + ": " + why;
  }
  return std::nullopt;
}

}  // namespace ftasim::output
