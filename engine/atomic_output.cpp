// AtomicOutput: owned temporaries of outputs, and the one rename(2) that commits them.
#include "engine/atomic_output.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/temporary_file.h"

namespace ftasim::engine {

namespace {

std::string reason(int error) { return std::strerror(error); }

}  // namespace

AtomicOutputError::AtomicOutputError(Step step, int error, const std::string& target, const std::string& what)
    : std::runtime_error(what), step_(step), error_(error), target_(target) {}

AtomicOutput::AtomicOutput(std::string target, Kind kind)
    : target_(std::move(target)), temporary_(temporary_path_for(target_)), kind_(kind) {
  using Step = AtomicOutputError::Step;
  if (kind_ == Kind::File) {
    fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      const int error = errno;
      throw AtomicOutputError(Step::Create, error, target_, target_ + ": cannot write: " + reason(error));
    }
  } else {
    if (::mkdir(temporary_.c_str(), 0777) != 0) {
      const int error = errno;
      throw AtomicOutputError(Step::Create, error, target_, target_ + ": cannot write: " + reason(error));
    }
    // The folder's own descriptor holds its ownership (an flock works on folders too).
    fd_ = ::open(temporary_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) {
      const int error = errno;
      ::rmdir(temporary_.c_str());
      throw AtomicOutputError(Step::Open, error, target_,
                              target_ + ": cannot open its temporary folder: " + reason(error));
    }
  }
  try {
    own_temporary(fd_, temporary_);
  } catch (const std::system_error& e) {
    discard();
    throw AtomicOutputError(Step::Lock, e.code().value(), target_, e.what());
  }
}

AtomicOutput::~AtomicOutput() { discard(); }

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : target_(std::move(other.target_)), temporary_(std::move(other.temporary_)), kind_(other.kind_),
      fd_(std::exchange(other.fd_, -1)), committed_(other.committed_) {}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& other) noexcept {
  if (this != &other) {
    discard();
    target_ = std::move(other.target_);
    temporary_ = std::move(other.temporary_);
    kind_ = other.kind_;
    fd_ = std::exchange(other.fd_, -1);
    committed_ = other.committed_;
  }
  return *this;
}

int AtomicOutput::duplicate_fd() const {
  // The duplicate shares the open file, and so the lock, but closing it leaves ours open.
  const int fd = fd_ < 0 ? -1 : ::fcntl(fd_, F_DUPFD_CLOEXEC, 3);
  if (fd < 0) {
    const int error = fd_ < 0 ? EBADF : errno;
    throw AtomicOutputError(AtomicOutputError::Step::Duplicate, error, target_,
                            target_ + ": cannot write: " + reason(error));
  }
  return fd;
}

std::FILE* AtomicOutput::open_stream() const {
  const int fd = duplicate_fd();
  std::FILE* stream = ::fdopen(fd, "wb");
  if (!stream) {
    const int error = errno;
    ::close(fd);
    throw AtomicOutputError(AtomicOutputError::Step::Duplicate, error, target_,
                            target_ + ": cannot write: " + reason(error));
  }
  return stream;
}

void AtomicOutput::commit() {
  if (committed_) return;
  if (fd_ < 0)  // discarded, or a failed constructor's: nothing to put in place
    throw std::logic_error(target_ + ": committed after its temporary was discarded");
  // The one rename of ftasim's outputs. The lock is held across it (fd_ stays open), so a
  // cleanup in another process never takes the temporary for a stale one before it is in place.
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    throw AtomicOutputError(AtomicOutputError::Step::Commit, error, target_,
                            target_ + ": cannot rename into place: " + reason(error));
  }
  committed_ = true;
  ::close(fd_);
  fd_ = -1;
}

void AtomicOutput::discard() {
  if (fd_ < 0) return;
  if (!committed_) {
    if (kind_ == Kind::File) {
      ::unlink(temporary_.c_str());
    } else {
      std::error_code ignored;
      std::filesystem::remove_all(temporary_, ignored);
    }
  }
  ::close(fd_);  // after the removal: never seen unowned
  fd_ = -1;
}

}  // namespace ftasim::engine
