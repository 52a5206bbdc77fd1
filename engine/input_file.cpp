// Opening input files safely: type checks before and after the open, no blocking, a size cap.
#include "engine/input_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace ftasim::engine {

namespace {

// The kind of a file that is not a regular one, for messages.
const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::optional<InputProblem> not_regular(mode_t mode) {
  if (S_ISDIR(mode)) return InputProblem{"is a folder, not a file"};
  return InputProblem{fmt::format("is {}, not a regular file", kind_of(mode))};
}

std::string mebibytes(std::uint64_t bytes) { return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / 1048576.0); }

}  // namespace

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    size_ = other.size_;
    other.fd_ = -1;
  }
  return *this;
}

std::optional<InputProblem> open_regular_file(const std::string& path, InputFile& file, std::uint64_t max_bytes,
                                              const char* what) {
  if (path.empty()) return InputProblem{"no file named (the name is empty)"};
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return InputProblem{std::string("cannot open file: ") + std::strerror(errno)};
  if (!S_ISREG(st.st_mode)) return not_regular(st.st_mode);
  // O_NONBLOCK: should the path become a FIFO after the stat, the open still returns at once.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return InputProblem{std::string("cannot open file: ") + std::strerror(errno)};
  InputFile opened(fd, 0);
  if (::fstat(fd, &st) != 0) return InputProblem{std::string("cannot read file: ") + std::strerror(errno)};
  if (!S_ISREG(st.st_mode)) return not_regular(st.st_mode);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (max_bytes > 0 && size > max_bytes)
    return InputProblem{fmt::format("is {} bytes ({}), more than the {} bytes ({}) {} may be", size, mebibytes(size),
                                    max_bytes, mebibytes(max_bytes), what)};
  file = InputFile(opened.release(), size);
  return std::nullopt;
}

std::optional<InputProblem> read_regular_file(const std::string& path, std::string& text, std::uint64_t max_bytes,
                                              const char* what) {
  InputFile file;
  if (auto problem = open_regular_file(path, file, max_bytes, what)) return problem;
  std::string out;
  out.resize(static_cast<std::size_t>(file.size()));
  std::size_t done = 0;
  // Read to the end, not to the size seen at the open: a file that grows meanwhile is read up to
  // the cap and then refused, never read forever.
  for (;;) {
    if (done == out.size()) out.resize(out.size() + 65536);
    const ssize_t n = ::read(file.fd(), out.data() + done, out.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return InputProblem{std::string("cannot read file: ") + std::strerror(errno)};
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
    if (max_bytes > 0 && done > max_bytes)
      return InputProblem{fmt::format("grew past the {} {} may be while it was read", mebibytes(max_bytes), what)};
  }
  out.resize(done);
  text = std::move(out);
  return std::nullopt;
}

}  // namespace ftasim::engine
