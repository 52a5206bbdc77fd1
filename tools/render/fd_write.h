// Writing a whole buffer to a file descriptor: the one loop the PNG files, the PNG sequence and the ffmpeg pipe share.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>

#include <unistd.h>

namespace ftasim::render {

// Writes all of `bytes` to fd, retrying after signals and short writes; 0 or an errno.
inline int write_all(int fd, const std::uint8_t* bytes, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, bytes, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    bytes += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace ftasim::render
