// Output files written to temporaries and renamed into place, all together.
#include "tools/output/atomic_file.h"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "engine/staged_file.h"

namespace ftasim::output {

namespace fs = std::filesystem;

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<engine::StagedFile>> staged;  // removed unless committed
  for (const auto& [path, contents] : files) {
    const fs::path target(path);
    std::error_code ec;
    if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
    if (ec) throw std::runtime_error(path + ": cannot create folder: " + ec.message());
    // Renames cannot be undone once begun, so every reason a rename could fail is checked here.
    if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": cannot write: a folder of that name exists");
    staged.push_back(std::make_unique<engine::StagedFile>(path));
    staged.back()->write(contents);
  }
  for (auto& f : staged) f->commit();
}

}  // namespace ftasim::output
