// StagedFile: an output streamed to a temporary beside its target and renamed into place on commit.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

#include "engine/atomic_output.h"

namespace ftasim::engine {

// Outputs are never half-written: a reader sees either no file or the whole one. A buffered
// stream over an AtomicOutput, which owns the temporary and makes the commit. Destroyed without
// commit(), the temporary is removed. Failures throw std::runtime_error naming the path.
class StagedFile {
 public:
  explicit StagedFile(std::string path);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  void write(std::string_view text);
  // Flushes and closes the stream, then commits; after a failure the temporary is already gone.
  // Once it has run (even after a failure), a second call does nothing.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  AtomicOutput output_;
  std::FILE* file_ = nullptr;
};

}  // namespace ftasim::engine
