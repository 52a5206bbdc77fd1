// Tests of engine/temporary_file: owned temporaries survive a cleanup, stale ones (their owner gone) do not.
#include "engine/temporary_file.h"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace ftasim::engine {
namespace {

namespace fs = std::filesystem;

// The temporary of `target`, created and owned as AtomicOutput does it (engine/atomic_output.h),
// but left in place when the descriptor closes: what a killed owner leaves.
int create_owned(const std::string& target) {
  const std::string tmp = temporary_path_for(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd >= 0) own_temporary(fd, tmp);
  return fd;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ftasim_temporary_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(TemporaryFile, IsNamedForItsTargetAndThisProcess) {
  EXPECT_EQ(temporary_path_for("out/replay.ftr"), "out/replay.ftr.tmp." + std::to_string(::getpid()));
}

TEST(TemporaryFile, AnOwnedTemporaryIsKeptAndAClosedOneIsRemoved) {
  const fs::path d = scratch("owned");
  const std::string target = (d / "summary.json").string();
  const int owned = create_owned(target);
  ASSERT_GE(owned, 0);
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"summary.json"}), 0u);
  EXPECT_TRUE(fs::exists(temporary_path_for(target)));
  ::close(owned);  // the owner lets go: the lock goes with the descriptor
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"summary.json"}), 1u);
  EXPECT_FALSE(fs::exists(temporary_path_for(target)));
  fs::remove_all(d);
}

TEST(TemporaryFile, OnlyTemporariesOfTheNamedTargetsAreTouched) {
  const fs::path d = scratch("names");
  for (const char* name : {"replay.ftr.tmp.123", "replay.ftr.tmp.", "replay.ftr.tmp.12x", "poster.png.tmp.99",
                           "replay.ftr", "xreplay.ftr.tmp.5", "notes.txt"})
    std::ofstream(d / name) << "x";
  fs::create_directories(d / "frames.tmp.77");
  std::ofstream(d / "frames.tmp.77" / "frame_000001.png") << "x";
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"replay.ftr", "frames"}), 2u);
  EXPECT_FALSE(fs::exists(d / "replay.ftr.tmp.123"));
  EXPECT_FALSE(fs::exists(d / "frames.tmp.77"));  // a folder, with what it holds
  for (const char* kept : {"replay.ftr.tmp.", "replay.ftr.tmp.12x", "poster.png.tmp.99", "replay.ftr",
                           "xreplay.ftr.tmp.5", "notes.txt"})
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  fs::remove_all(d);
}

TEST(TemporaryFile, WhatAKilledOwnerLeftIsStale) {
  const fs::path d = scratch("killed");
  const std::string target = (d / "timeseries.csv").string();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the owner: makes its temporary, says so, and waits to be killed
    const int fd = create_owned(target);
    const char c = fd >= 0 && ::write(fd, "partial", 7) == 7 ? '1' : '0';
    (void)!::write(ready[1], &c, 1);
    for (;;) ::pause();
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, '1');
  const fs::path left = d / ("timeseries.csv.tmp." + std::to_string(child));
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"timeseries.csv"}), 0u) << "removed a live run's temporary";
  EXPECT_TRUE(fs::exists(left));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(fs::exists(left));  // SIGKILL leaves it behind ...
  EXPECT_EQ(remove_stale_temporaries(d.string(), {"timeseries.csv"}), 1u);  // ... and the next run removes it
  EXPECT_FALSE(fs::exists(left));
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(d);
}

TEST(TemporaryFile, AFailedLockIsOneErrorNamingTheTemporary) {
  try {
    own_temporary(-1, "out/replay.ftr.tmp.1");  // flock on no descriptor: EBADF
    FAIL() << "no error";
  } catch (const std::system_error& e) {
    EXPECT_EQ(std::string(e.what()), "out/replay.ftr.tmp.1: cannot lock the temporary: Bad file descriptor");
    EXPECT_EQ(e.code().value(), EBADF);
  }
}

}  // namespace
}  // namespace ftasim::engine
