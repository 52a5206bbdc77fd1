// Output files written to temporaries and renamed into place.
#include "tools/output/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace ftasim::output {

namespace fs = std::filesystem;

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::pair<fs::path, fs::path>> staged;  // (temporary, target)
  const auto discard = [&] {
    std::error_code ignored;
    for (const auto& [tmp, target] : staged) fs::remove(tmp, ignored);
  };
  for (const auto& [path, contents] : files) {
    const fs::path target(path);
    std::error_code ec;
    if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
    if (ec) {
      discard();
      throw std::runtime_error(path + ": cannot create folder: " + ec.message());
    }
    // Renames cannot be undone once begun, so every reason a rename could fail is checked here.
    if (fs::is_directory(target, ec)) {
      discard();
      throw std::runtime_error(path + ": cannot write: a folder of that name exists");
    }
    fs::path tmp = target;
    tmp += ".tmp." + std::to_string(::getpid());
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << contents;
    out.close();
    if (!out) {
      const std::string why = std::strerror(errno);
      fs::remove(tmp, ec);
      discard();
      throw std::runtime_error(path + ": cannot write: " + why);
    }
    staged.emplace_back(tmp, target);
  }
  for (const auto& [tmp, target] : staged) {
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
      discard();
      throw std::runtime_error(target.string() + ": cannot rename into place: " + ec.message());
    }
  }
}

}  // namespace ftasim::output
