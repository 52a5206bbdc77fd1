// Test helper: the ftasim binary started as a child process, to be signalled at chosen moments and reaped with its status.
#pragma once

#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/tools/cli/run_ftasim.h"

namespace ftasim::testing {

class Child {
 public:
  // Starts FTASIM_BINARY with `args` in the source folder, stdout and stderr into files of `dir`.
  Child(const std::vector<std::string>& args, const std::filesystem::path& dir) : dir_(dir) {
    // Everything the child needs is made before the fork: between fork and exec only
    // async-signal-safe calls (the test process may have threads).
    std::string binary = FTASIM_BINARY;
    std::vector<std::string> copy = args;
    std::vector<char*> argv{binary.data()};
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out_path = (dir / "child.out").string(), err_path = (dir / "child.err").string();
    // Emptied here, not in the child: a test that polls them must never read an earlier child's.
    for (const std::string& p : {out_path, err_path}) ::close(::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644));
    pid_ = ::fork();
    if (pid_ == 0) {
      // The child starts as ftasim would from a shell: interrupt signals at their defaults and
      // unblocked, whatever the test program set for itself.
      for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::signal(s, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      if (::chdir(FTASIM_SOURCE_DIR) != 0) ::_exit(126);
      const int out = ::open(out_path.c_str(), O_WRONLY | O_APPEND);
      const int err = ::open(err_path.c_str(), O_WRONLY | O_APPEND);
      ::dup2(out, 1);
      ::dup2(err, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int s) const { ::kill(pid_, s); }

  // Waits up to `limit` for the child to end; its raw wait status, or -1 when it is still running
  // (then it is killed, so that a test never hangs).
  int wait(std::chrono::seconds limit = std::chrono::seconds(60)) {
    const auto until = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }
  // Whether the child is still running (not reaped).
  bool running() {
    int status = 0;
    if (reaped_) return false;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      reaped_ = true;
      status_ = status;
      return false;
    }
    return true;
  }
  std::string err() const { return slurp(dir_ / "child.err"); }
  std::string out() const { return slurp(dir_ / "child.out"); }

 private:
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

// Polls `ready` every few milliseconds for up to `limit`; whether it became true.
inline bool eventually(const std::function<bool()>& ready, std::chrono::milliseconds limit = std::chrono::seconds(30)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return ready();
}

// The names in `dir` that look like temporaries ("*.tmp.<pid>").
inline std::vector<std::string> temporaries_in(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().filename().string());
  return found;
}

}  // namespace ftasim::testing
