// Opening input files safely: regular files only (never blocking on a FIFO or reading a device forever), with a size cap.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace ftasim::engine {

// Caps on what ftasim reads whole into memory (docs/scenarios.md says them to users).
inline constexpr std::uint64_t kMaxScenarioBytes = 64ull << 20;  // a scenario file
inline constexpr std::uint64_t kMaxCsvBytes = 64ull << 20;       // a rotor-commands CSV

// An open regular file; closed when destroyed.
class InputFile {
 public:
  InputFile() = default;
  InputFile(int fd, std::uint64_t size) : fd_(fd), size_(size) {}
  ~InputFile();
  InputFile(InputFile&& other) noexcept : fd_(other.fd_), size_(other.size_) { other.fd_ = -1; }
  InputFile& operator=(InputFile&& other) noexcept;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  int fd() const { return fd_; }
  std::uint64_t size() const { return size_; }
  int release() { return std::exchange(fd_, -1); }  // the descriptor, no longer closed here

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// Why a file cannot be read, in words that follow "<file>: ": "cannot open file: No such file
// or directory", "is a FIFO, not a regular file", "is a folder, not a file",
// "is 83886080 bytes (80.0 MiB), more than the 67108864 bytes (64.0 MiB) a scenario file may be".
struct InputProblem {
  std::string words;
};

// Opens `path` for reading when it is a regular file. The type is checked before the open (a
// FIFO's open would block until a writer comes) and again on the open descriptor (the path may
// have changed in between); the open never blocks. `max_bytes` 0 means no cap; `what` names the
// kind of file in the cap's message ("a scenario file").
std::optional<InputProblem> open_regular_file(const std::string& path, InputFile& file, std::uint64_t max_bytes = 0,
                                              const char* what = "the file");

// The whole of a regular file into `text`, under the same rules.
std::optional<InputProblem> read_regular_file(const std::string& path, std::string& text, std::uint64_t max_bytes,
                                              const char* what);

}  // namespace ftasim::engine
