// End-to-end tests of `ftasim render` under signals: SIGINT, SIGTERM and SIGHUP stop it with 128 + the signal and leave nothing; after SIGKILL the next render cleans up.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/tools/cli/run_ftasim.h"
#include "tests/tools/render/test_replay.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace ftasim::testing;
using Clock = std::chrono::steady_clock;

// One Tetracopter circling for 400 s at 50 Hz: no render below can finish before it is signalled
// (12000 frames of 640 x 360 at 30 fps), so every signal lands mid-render.
// Its 2 MB go when the test program ends.
struct ScratchFolder {
  fs::path path;
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

const std::string& long_replay() {
  static const ScratchFolder folder{scratch("render_signal_replay")};
  static const std::string path = [] {
    const fs::path& d = folder.path;
    const auto header = ftasim::render::testing::test_header(1);
    ftasim::engine::ReplayWriter w((d / "long.ftr").string(), header);
    ftasim::render::testing::TestFrame f = ftasim::render::testing::level_modules({{0, 0, 1}}, 1400.0);
    for (int i = 0; i <= 20000; ++i) {
      const double t = 0.02 * i;
      f.pose[0] = 2.0 * std::cos(0.3 * t);
      f.pose[1] = 2.0 * std::sin(0.3 * t);
      w.write_frame(t, f.pose, f.body, f.rotor_speed_rad_s, f.flags);
    }
    w.finish("ok");
    return (d / "long.ftr").string();
  }();
  return path;
}

std::vector<std::string> tree_of(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(d)) names.push_back(fs::relative(e.path(), d).string());
  std::sort(names.begin(), names.end());
  return names;
}

// The processes (ffmpeg, ftasim) whose command line names `text`: an output folder unique to a test.
std::vector<pid_t> processes_naming(const std::string& text) {
  std::vector<pid_t> pids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(text) != std::string::npos) pids.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return pids;
}

// `ftasim render` started as a child with stderr to `log`, the interrupt signals at their
// defaults and unblocked whatever this test program does.
pid_t start_render(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {FTASIM_BINARY, "render"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, FTASIM_BINARY, &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return err == 0 ? pid : -1;
}

// The child's wait status; a child still running after `limit` is killed and -1 returned.
int wait_exit(pid_t pid, std::chrono::seconds limit = std::chrono::seconds(60)) {
  const auto end = Clock::now() + limit;
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    if (Clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Polls (every 5 ms, for up to 60 s on a busy machine) until `ready` holds; whether it did.
template <class F>
bool eventually(F ready) {
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// The render's temporary in `out`: "<target>.tmp.<pid>", file or folder; empty while there is none.
fs::path temporary_in(const fs::path& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return e.path();
  }
  return {};
}

// How far the render has got: PNGs in the sequence's temporary folder, or bytes ffmpeg wrote.
std::uintmax_t progress(const fs::path& tmp) {
  std::error_code ec;
  if (fs::is_directory(tmp, ec)) {
    std::uintmax_t n = 0;
    for (const auto& e : fs::directory_iterator(tmp, ec)) n += e.path().extension() == ".png";
    return n;
  }
  const std::uintmax_t size = fs::file_size(tmp, ec);
  return ec ? 0 : size;
}

enum class When { TemporaryAppears, AfterSomeFrames };

struct Case {
  std::string target;  // "v.mp4", "frames/" or "x.png"
  std::vector<std::string> flags;
  int signal;
  When when;
};

std::string describe(const Case& c) {
  return c.target + " " + strsignal(c.signal) + (c.when == When::TemporaryAppears ? " at once" : " after frames");
}

// Starts the render, signals it at the moment asked, and checks that it stopped cleanly.
void expect_clean_stop(const Case& c, const fs::path& d) {
  SCOPED_TRACE(describe(c));
  const fs::path out = d / "out";
  fs::create_directories(out);
  std::vector<std::string> args = {long_replay(), "--out", (out / c.target).string()};
  args.insert(args.end(), c.flags.begin(), c.flags.end());
  const pid_t pid = start_render(args, d / "stderr.txt");
  ASSERT_GT(pid, 0);
  // "At once" is as soon as the render has made its temporary: before that it has not yet
  // installed its handlers (a signal then is a plain death, with nothing written).
  ASSERT_TRUE(eventually([&] { return !temporary_in(out).empty(); })) << "no temporary appeared";
  if (c.when == When::AfterSomeFrames) {
    // Three PNGs of a sequence, or ffmpeg's first encoded kilobytes.
    const std::uintmax_t enough = c.target == "frames/" ? 3 : 2048;
    EXPECT_TRUE(eventually([&] { return progress(temporary_in(out)) >= enough; })) << "no frames appeared";
  }
  ASSERT_EQ(::kill(pid, c.signal), 0);
  const int status = wait_exit(pid);
  const std::string err = slurp(d / "stderr.txt");
  ASSERT_TRUE(status >= 0 && WIFEXITED(status)) << "status " << status << " (signal death or hung): " << err;
  EXPECT_EQ(WEXITSTATUS(status), 128 + c.signal) << err;
  EXPECT_NE(err.find(std::string("ftasim: interrupted by SIG") + sigabbrev_np(c.signal)), std::string::npos) << err;
  EXPECT_EQ(lines(err), 1) << err;
  EXPECT_TRUE(tree_of(out).empty()) << ::testing::PrintToString(tree_of(out));  // no output, no temporary
  EXPECT_TRUE(processes_naming(out.string()).empty()) << "ffmpeg (or ftasim) left running";
  fs::remove_all(out);
}

const std::vector<std::string> kVideo = {"--width", "640", "--height", "360"};

TEST(RenderSignals, AnMp4StopsCleanlyOnSigintAndSigterm) {
  const fs::path d = scratch("render_signal_mp4");
  for (const int s : {SIGINT, SIGTERM})
    for (const When w : {When::TemporaryAppears, When::AfterSomeFrames}) expect_clean_stop({"v.mp4", kVideo, s, w}, d);
}

TEST(RenderSignals, ASequenceStopsCleanlyOnSigintAndSigterm) {
  const fs::path d = scratch("render_signal_seq");
  for (const int s : {SIGINT, SIGTERM})
    for (const When w : {When::TemporaryAppears, When::AfterSomeFrames}) expect_clean_stop({"frames/", kVideo, s, w}, d);
}

TEST(RenderSignals, OneLargePngStopsCleanlyOnSighup) {
  // One frame that takes seconds to draw and encode: the stop comes at the check before the commit.
  const fs::path d = scratch("render_signal_png");
  expect_clean_stop({"x.png", {"--width", "4096", "--height", "4096", "--aa", "msaa"}, SIGHUP, When::TemporaryAppears},
                    d);
}

// Whether another open file of `path` can take its flock: true once no live process owns it.
bool lock_is_free(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

// SIGKILL cannot be caught: the temporary stays. ffmpeg, its input ended, exits by itself and
// gives up the temporary's ownership; the next render into the folder removes it and succeeds.
void expect_next_render_cleans_up_after_sigkill(const std::string& target, const fs::path& d) {
  SCOPED_TRACE(target);
  const fs::path out = d / "out";
  fs::create_directories(out);
  std::vector<std::string> args = {long_replay(), "--out", (out / target).string()};
  args.insert(args.end(), kVideo.begin(), kVideo.end());
  const pid_t pid = start_render(args, d / "stderr.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(eventually([&] { return progress(temporary_in(out)) >= (target == "frames/" ? 3u : 2048u); }));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const int status = wait_exit(pid);
  ASSERT_TRUE(status >= 0 && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  const fs::path stale = temporary_in(out);
  ASSERT_FALSE(stale.empty()) << "a SIGKILLed render leaves its temporary";
  EXPECT_TRUE(eventually([&] { return lock_is_free(stale); })) << "still owned long after the render died";
  EXPECT_TRUE(eventually([&] { return processes_naming(out.string()).empty(); })) << "ffmpeg kept running";
  const Result again = run_ftasim("render '" + long_replay() + "' --out '" + (out / target).string() +
                                  "' --from 0 --to 0.5 --fps 10 --width 64 --height 48");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_FALSE(fs::exists(stale));
  const std::vector<std::string> left = tree_of(out);
  if (target == "frames/") {
    EXPECT_EQ(left.size(), 7u) << ::testing::PrintToString(left);  // frames/ and its 6 PNGs
    EXPECT_EQ(left.front(), "frames");
  } else {
    EXPECT_EQ(left, std::vector<std::string>{target}) << ::testing::PrintToString(left);
  }
  fs::remove_all(out);
}

TEST(RenderSignals, AfterSigkillTheNextRenderRemovesTheStaleMp4Temporary) {
  expect_next_render_cleans_up_after_sigkill("v.mp4", scratch("render_sigkill_mp4"));
}

TEST(RenderSignals, AfterSigkillTheNextRenderRemovesTheStaleSequenceFolder) {
  expect_next_render_cleans_up_after_sigkill("frames/", scratch("render_sigkill_seq"));
}

}  // namespace
