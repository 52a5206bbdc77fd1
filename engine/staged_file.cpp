// StagedFile: temporary-then-rename output files.
#include "engine/staged_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include "engine/temporary_file.h"

namespace ftasim::engine {

StagedFile::StagedFile(std::string path) : path_(std::move(path)) {
  tmp_path_ = temporary_path_for(path_);
  file_ = create_owned_temporary(tmp_path_, path_);  // locked while open: a later run can tell it is not stale
}

StagedFile::~StagedFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_path_.c_str());
  }
}

void StagedFile::write(std::string_view text) {
  if (!file_) throw std::logic_error(path_ + ": written after commit");
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
    throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
}

void StagedFile::commit() {
  if (!file_) return;
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    std::remove(tmp_path_.c_str());
    throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) {
    std::remove(tmp_path_.c_str());
    throw std::runtime_error(path_ + ": cannot rename into place: " + ec.message());
  }
}

}  // namespace ftasim::engine
