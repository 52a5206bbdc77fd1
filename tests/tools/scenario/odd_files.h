// Test helpers for inputs that are not plain files: FIFOs, sparse files over a cap, and a watchdog for reads that could block.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ftasim::scenario::testing {

// A FIFO at `path` (replacing nothing: the caller's folder is fresh).
inline void make_fifo(const std::filesystem::path& path) {
  if (::mkfifo(path.c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed for " + path.string());
}

// A file of `bytes` bytes that takes no disk space (a hole), to test size caps.
inline void make_sparse_file(const std::filesystem::path& path, std::uint64_t bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error("cannot create " + path.string());
  const int rc = ::ftruncate(fd, static_cast<off_t>(bytes));
  ::close(fd);
  if (rc != 0) throw std::runtime_error("ftruncate failed for " + path.string());
}

// Runs `read` (which returns the error it got, or "(no error)") on a thread and gives it 10 s.
// A read that blocks on the FIFO at `fifo` fails the test instead of hanging it: the FIFO is
// then opened for writing and closed, so that the blocked reader sees its end and the thread
// can be joined.
inline std::string within_seconds(const std::filesystem::path& fifo, const std::function<std::string()>& read) {
  std::packaged_task<std::string()> task(read);
  std::future<std::string> result = task.get_future();
  std::thread worker(std::move(task));
  if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    ADD_FAILURE() << "the read of " << fifo << " blocked for 10 s";
    // A blocked open of the FIFO for reading returns once a writer comes; then the read ends.
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd >= 0) ::close(fd);
  }
  worker.join();
  return result.get();
}

}  // namespace ftasim::scenario::testing
