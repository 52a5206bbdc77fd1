// StagedFile: a buffered stream over an AtomicOutput.
#include "engine/staged_file.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ftasim::engine {

// Owned while it lives: a later run can tell the temporary from a killed run's.
StagedFile::StagedFile(std::string path) : path_(std::move(path)), output_(path_, AtomicOutput::Kind::File) {
  file_ = output_.open_stream();
}

StagedFile::~StagedFile() {
  if (file_) std::fclose(file_);
  // output_ goes next, and removes the temporary unless committed.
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
  try {
    if (!flushed || !closed) throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
    output_.commit();
  } catch (...) {
    output_.discard();  // the temporary goes at once, as the caller may not destroy this soon
    throw;
  }
}

}  // namespace ftasim::engine
