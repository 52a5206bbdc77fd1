// Test helper: a Unix socket bound at a path, the one special file a test cannot make with a single call.
#pragma once

#include <cstring>
#include <string>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace ftasim::testing {

// A listening-ready AF_UNIX socket bound at `path` while it lives; ok() says whether it is.
class BoundSocket {
 public:
  explicit BoundSocket(const std::string& path) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) return;
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) bound_ = true;
  }
  ~BoundSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  BoundSocket(const BoundSocket&) = delete;
  BoundSocket& operator=(const BoundSocket&) = delete;
  bool ok() const { return bound_; }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

}  // namespace ftasim::testing
