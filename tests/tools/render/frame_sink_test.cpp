// Tests of tools/render/frame_sink: outputs appear whole on finish() or not at all; errors come before rendering; temporaries owned, ffmpeg apart.
#include "tools/render/frame_sink.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "engine/temporary_file.h"
#include "tools/render/png_file.h"

namespace ftasim::render {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ftasim_sink_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Everything under d, relative, sorted: what a reader would find there.
std::vector<std::string> tree_of(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(d)) names.push_back(fs::relative(e.path(), d).string());
  std::sort(names.begin(), names.end());
  return names;
}

// A frame that differs from frame to frame, so that misnumbered or repeated frames are caught.
Image test_frame(int width, int height, int index) {
  Image image{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3)};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = &image.rgb[(std::size_t(y) * width + x) * 3];
      p[0] = std::uint8_t(x * 4 + index * 20);
      p[1] = std::uint8_t(y * 4);
      p[2] = std::uint8_t(((x / 8 + y / 8 + index) % 2) * 200);
    }
  return image;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const RenderOutputError& e) {
    return e.what();
  }
  return "(no RenderOutputError)";
}

void expect_one_line_naming(const std::string& message, const std::string& path) {
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// Sets PATH for one test and puts it back.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& path) {
    if (const char* old = std::getenv("PATH")) old_ = old;
    ::setenv("PATH", path.c_str(), 1);
  }
  ~ScopedPath() {
    if (old_)
      ::setenv("PATH", old_->c_str(), 1);
    else
      ::unsetenv("PATH");
  }

 private:
  std::optional<std::string> old_;
};

// ffprobe's key=value report of the first video stream, frames counted by decoding.
std::map<std::string, std::string> probe_video(const fs::path& video) {
  const std::string command = "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                              "stream=codec_name,width,height,nb_read_frames -of default=noprint_wrappers=1 '" +
                              video.string() + "'";
  std::map<std::string, std::string> fields;
  std::FILE* p = ::popen(command.c_str(), "r");
  if (!p) return fields;
  char line[256];
  while (std::fgets(line, sizeof line, p)) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    if (const auto eq = s.find('='); eq != std::string::npos) fields[s.substr(0, eq)] = s.substr(eq + 1);
  }
  fields["exit"] = std::to_string(::pclose(p));
  return fields;
}

bool no_child_processes_left() {
  int status = 0;
  return ::waitpid(-1, &status, WNOHANG) == -1 && errno == ECHILD;
}

TEST(FrameSink, SinkKindOfFollowsTheOutPath) {
  const fs::path d = fresh_dir("kind");
  fs::create_directories(d / "frames");
  fs::create_directories(d / "folder.png");
  EXPECT_EQ(sink_kind_of((d / "x.png").string()), SinkKind::Png);
  EXPECT_EQ(sink_kind_of((d / "X.PNG").string()), SinkKind::Png);
  EXPECT_EQ(sink_kind_of((d / "x.mp4").string()), SinkKind::Mp4);
  EXPECT_EQ(sink_kind_of((d / "new" / "").string()), SinkKind::PngSequence);  // trailing '/'
  EXPECT_EQ(sink_kind_of((d / "frames").string()), SinkKind::PngSequence);    // an existing folder
  EXPECT_EQ(sink_kind_of((d / "folder.png" / "").string()), SinkKind::PngSequence);
  expect_one_line_naming(error_of([&] { sink_kind_of((d / "x.gif").string()); }), (d / "x.gif").string());
  expect_one_line_naming(error_of([&] { sink_kind_of((d / "noext").string()); }), (d / "noext").string());
  const std::string m = error_of([&] { sink_kind_of((d / "folder.png").string()); });
  expect_one_line_naming(m, (d / "folder.png").string());
  EXPECT_NE(m.find("is a folder"), std::string::npos) << m;
  fs::remove_all(d);
}

TEST(FrameSink, SinglePngAppearsOnlyOnFinish) {
  const fs::path d = fresh_dir("single");
  const fs::path out = d / "frame.png";
  const Image frame = test_frame(48, 30, 0);
  auto sink = open_sink(out.string(), 48, 30, 30.0);
  sink->write(frame);
  EXPECT_FALSE(fs::exists(out));
  // A .png holds one frame: a second is refused rather than silently overwriting the first.
  expect_one_line_naming(error_of([&] { sink->write(frame); }), out.string());
  sink->finish();
  sink.reset();
  EXPECT_EQ(tree_of(d), std::vector<std::string>{"frame.png"});
  EXPECT_TRUE(read_png(out.string()).rgb == frame.rgb);
  fs::remove_all(d);
}

TEST(FrameSink, SequenceOfThreeLandsAsNumberedFilesOnFinish) {
  const fs::path d = fresh_dir("sequence");
  const fs::path out = d / "frames";
  auto sink = open_sink(out.string() + "/", 32, 16, 30.0);
  for (int i = 0; i < 3; ++i) sink->write(test_frame(32, 16, i));
  EXPECT_FALSE(fs::exists(out));
  sink->finish();
  sink.reset();
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"frames", "frames/frame_000000.png", "frames/frame_000001.png",
                                                  "frames/frame_000002.png"}));
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    EXPECT_TRUE(read_png((out / name).string()).rgb == test_frame(32, 16, i).rgb) << name;
  }
  fs::remove_all(d);
}

TEST(FrameSink, SequenceReplacesAnEmptyFolderAndRefusesOneWithFiles) {
  const fs::path d = fresh_dir("sequence_existing");
  fs::create_directories(d / "empty");
  auto sink = open_sink((d / "empty").string(), 8, 8, 30.0);  // an existing folder, no '/'
  sink->write(test_frame(8, 8, 0));
  sink->finish();
  EXPECT_EQ(tree_of(d / "empty"), std::vector<std::string>{"frame_000000.png"});

  // The folder now holds a frame: a second render into it is refused up front, and the old
  // frame is left as it was.
  const std::string again = (d / "empty").string() + "/";
  const std::string m = error_of([&] { open_sink(again, 8, 8, 30.0); });
  expect_one_line_naming(m, again);
  EXPECT_NE(m.find("already holds files"), std::string::npos) << m;
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"empty", "empty/frame_000000.png"}));
  fs::remove_all(d);
}

TEST(FrameSink, SequenceIntoALinkedFolderLandsInTheFolder) {
  const fs::path d = fresh_dir("sequence_link");
  fs::create_directories(d / "real");
  fs::create_directory_symlink(d / "real", d / "link");
  auto sink = open_sink((d / "link" / "").string(), 8, 8, 30.0);
  sink->write(test_frame(8, 8, 0));
  sink->finish();
  EXPECT_TRUE(fs::is_symlink(d / "link"));
  EXPECT_EQ(tree_of(d / "real"), std::vector<std::string>{"frame_000000.png"});
  fs::remove_all(d);
}

TEST(FrameSink, DestroyedWithoutFinishLeavesNothing) {
  const fs::path d = fresh_dir("abandon");
  for (const std::string name : {"one.png", "seq/", "video.mp4"}) {
    const std::string out = (d / name).string();
    {
      auto sink = open_sink(out, 64, 48, 10.0);
      sink->write(test_frame(64, 48, 0));
      if (name != "one.png") sink->write(test_frame(64, 48, 1));  // a .png takes one frame
    }
    EXPECT_TRUE(tree_of(d).empty()) << name << ": " << ::testing::PrintToString(tree_of(d));
  }
  EXPECT_TRUE(no_child_processes_left());  // ffmpeg was stopped and reaped
  fs::remove_all(d);
}

TEST(FrameSink, FinishWithoutFramesIsAnErrorAndLeavesNothing) {
  const fs::path d = fresh_dir("empty_finish");
  for (const std::string name : {"one.png", "seq/", "video.mp4"}) {
    const std::string out = (d / name).string();
    auto sink = open_sink(out, 16, 16, 10.0);
    expect_one_line_naming(error_of([&] { sink->finish(); }), out);
    sink.reset();
    EXPECT_TRUE(tree_of(d).empty()) << name;
  }
  EXPECT_TRUE(no_child_processes_left());
  fs::remove_all(d);
}

TEST(FrameSink, BadOutputsAreRefusedBeforeAnyFrame) {
  const fs::path d = fresh_dir("bad");
  fs::create_directories(d / "folder.png");
  fs::create_directories(d / "folder.mp4");
  std::ofstream(d / "file") << "a file, not a folder";
  const auto expect_refused = [&](const std::string& out, int w, int h, double fps, const std::string& says) {
    const std::string m = error_of([&] { open_sink(out, w, h, fps); });
    expect_one_line_naming(m, out);
    EXPECT_NE(m.find(says), std::string::npos) << m;
  };
  for (const std::string name : {"x.png", "seq/", "x.mp4"}) {
    expect_refused((d / "missing" / name).string(), 16, 16, 30, "does not exist");
    expect_refused((d / "file" / name).string(), 16, 16, 30, "is not a folder");
    expect_refused((d / name).string(), 0, 16, 30, "not supported");
    expect_refused((d / name).string(), 16, -2, 30, "not supported");
  }
  expect_refused((d / "x.gif").string(), 16, 16, 30, "unknown output kind");
  expect_refused((d / "x").string(), 16, 16, 30, "unknown output kind");
  expect_refused((d / "folder.png").string(), 16, 16, 30, "is a folder");
  expect_refused((d / "folder.mp4").string(), 16, 16, 30, "is a folder");
  expect_refused((d / "file").string() + "/", 16, 16, 30, "not a folder");
  expect_refused((d / "odd.mp4").string(), 63, 48, 30, "odd");
  expect_refused((d / "odd.mp4").string(), 64, 47, 30, "odd");
  expect_refused((d / "still.mp4").string(), 64, 48, 0, "not positive");
  // Nothing was created by any of them.
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"file", "folder.mp4", "folder.png"}));
  fs::remove_all(d);
}

// The first way open_sink fails to refuse an output in `folder`, or "" when all three kinds are
// refused with one line naming the path.
std::string refusal_failure(const fs::path& folder) {
  for (const std::string name : {"x.png", "seq/", "x.mp4"}) {
    const std::string out = (folder / name).string();
    try {
      open_sink(out, 16, 16, 30);
      return out + ": no error";
    } catch (const RenderOutputError& e) {
      const std::string m = e.what();
      if (m.find(out) == std::string::npos || m.find('\n') != std::string::npos ||
          m.find("cannot write in folder") == std::string::npos) {
        return "unexpected message: " + m;
      }
    }
  }
  return "";
}

TEST(FrameSink, UnwritableFolderIsRefusedBeforeAnyFrame) {
  const fs::path folder = fresh_dir("unwritable");
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                              fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  std::string failure;
  if (::geteuid() != 0) {
    failure = refusal_failure(folder);
  } else {
    // Root writes through permission bits (and a chroot or container may have no read-only
    // mount to use): run the check in a child that has dropped to the user nobody.
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(out[0]);
      std::string f = (::setgid(65534) == 0 && ::setuid(65534) == 0) ? refusal_failure(folder) : "cannot drop to nobody";
      if (::write(out[1], f.data(), f.size()) < 0) ::_exit(2);
      ::_exit(f.empty() ? 0 : 1);
    }
    ::close(out[1]);
    char buf[512];
    ssize_t n;
    while ((n = ::read(out[0], buf, sizeof buf)) > 0) failure.append(buf, static_cast<std::size_t>(n));
    ::close(out[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_TRUE(WIFEXITED(status)) << failure;
  }
  EXPECT_EQ(failure, "");
  fs::permissions(folder, fs::perms::owner_all);
  EXPECT_TRUE(tree_of(folder).empty());
  fs::remove_all(folder);
}

TEST(FrameSink, WrongFrameSizeIsAnError) {
  const fs::path d = fresh_dir("frame_size");
  for (const std::string name : {"x.png", "seq/", "x.mp4"}) {
    const std::string out = (d / name).string();
    auto sink = open_sink(out, 16, 16, 30);
    expect_one_line_naming(error_of([&] { sink->write(test_frame(16, 8, 0)); }), out);
    expect_one_line_naming(error_of([&] { sink->write(Image{16, 16, std::vector<std::uint8_t>(7)}); }), out);
  }
  EXPECT_TRUE(tree_of(d).empty());
  fs::remove_all(d);
}

TEST(FrameSink, FfmpegIsAvailableHere) {
  // tools/deps.sh installs Debian's ffmpeg; the MP4 tests below rely on it.
  EXPECT_TRUE(ffmpeg_available());
}

TEST(FrameSink, Mp4OfTenFramesHasTheirCountAndSize) {
  const fs::path d = fresh_dir("mp4");
  fs::create_directories(d / "with space");
  const fs::path out = d / "with space" / "my flight.mp4";  // no shell between us and ffmpeg
  auto sink = open_sink(out.string(), 64, 48, 10.0);
  for (int i = 0; i < 10; ++i) sink->write(test_frame(64, 48, i));
  EXPECT_FALSE(fs::exists(out));
  sink->finish();
  sink.reset();
  EXPECT_EQ(tree_of(d / "with space"), std::vector<std::string>{"my flight.mp4"});
  const std::map<std::string, std::string> probe = probe_video(out);
  EXPECT_EQ(probe.count("exit") ? probe.at("exit") : "", "0");
  EXPECT_EQ(probe.count("codec_name") ? probe.at("codec_name") : "", "h264");  // Debian's ffmpeg has libx264
  EXPECT_EQ(probe.count("width") ? probe.at("width") : "", "64");
  EXPECT_EQ(probe.count("height") ? probe.at("height") : "", "48");
  EXPECT_EQ(probe.count("nb_read_frames") ? probe.at("nb_read_frames") : "", "10");
  EXPECT_TRUE(no_child_processes_left());
  fs::remove_all(d);
}

TEST(FrameSink, FfmpegMissingIsRefusedBeforeAnyFrame) {
  const fs::path d = fresh_dir("no_ffmpeg");
  const std::string out = (d / "x.mp4").string();
  {
    const ScopedPath path(d.string());  // a PATH with no ffmpeg on it
    EXPECT_FALSE(ffmpeg_available());
    const std::string m = error_of([&] { open_sink(out, 16, 16, 30); });
    expect_one_line_naming(m, out);
    EXPECT_NE(m.find("install Debian's ffmpeg"), std::string::npos) << m;
  }
  EXPECT_TRUE(tree_of(d).empty());
  fs::remove_all(d);
}

// An ffmpeg that dies mid-stream: the next frame gives an error with its last message, the
// process is not killed by SIGPIPE, and nothing is left.
TEST(FrameSink, FfmpegDyingMidStreamIsAnError) {
  const fs::path d = fresh_dir("ffmpeg_dies");
  fs::create_directories(d / "bin");
  const fs::path fake = d / "bin" / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "case \"$*\" in *-encoders*) echo ' V....D libx264              fake'; exit 0;; esac\n"
                         "exec 0<&-\n"
                         "echo 'some warning' >&2\n"
                         "echo 'fake ffmpeg: disk on fire' >&2\n"
                         "exit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  const std::string out = (d / "x.mp4").string();
  std::string message;
  bool threw_in_write = false;
  {
    const ScopedPath path((d / "bin").string());
    auto sink = open_sink(out, 320, 240, 30);
    // 20 frames of 230 kB: far more than the pipe holds, so a write must meet the closed pipe.
    try {
      for (int i = 0; i < 20; ++i) sink->write(test_frame(320, 240, i));
    } catch (const RenderOutputError& e) {
      message = e.what();
      threw_in_write = true;
    }
    if (!threw_in_write) message = error_of([&] { sink->finish(); });
    // After the failure, finish() says so rather than committing or waiting for anything.
    if (threw_in_write) expect_one_line_naming(error_of([&] { sink->finish(); }), out);
  }
  EXPECT_TRUE(threw_in_write);
  expect_one_line_naming(message, out);
  EXPECT_NE(message.find("fake ffmpeg: disk on fire"), std::string::npos) << message;
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"bin", "bin/ffmpeg"}));
  // SIGPIPE handling is as it was: default, not blocked, none pending.
  struct sigaction action {};
  ::sigaction(SIGPIPE, nullptr, &action);
  EXPECT_EQ(action.sa_handler, SIG_DFL);
  sigset_t mask, pending;
  ::pthread_sigmask(SIG_BLOCK, nullptr, &mask);
  ::sigpending(&pending);
  EXPECT_EQ(sigismember(&mask, SIGPIPE), 0);
  EXPECT_EQ(sigismember(&pending, SIGPIPE), 0);
  EXPECT_TRUE(no_child_processes_left());
  fs::remove_all(d);
}

// Whether another open file of `path` can take its flock now: false while a live process owns it.
bool lock_is_free(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

// The pids of the processes whose command line mentions `text` (ffmpeg gets the temporary's path).
std::vector<pid_t> processes_naming(const std::string& text) {
  std::vector<pid_t> pids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(text) != std::string::npos) pids.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return pids;
}

TEST(FrameSink, EveryTemporaryIsOwnedUntilTheRename) {
  const fs::path d = fresh_dir("owned");
  const std::string pid = std::to_string(::getpid());
  for (const std::string name : {"one.png", "seq", "video.mp4"}) {
    const fs::path target = d / name;
    const fs::path tmp = d / (name + ".tmp." + pid);
    auto sink = open_sink(target.string() + (name == "seq" ? "/" : ""), 64, 48, 10.0);
    sink->write(test_frame(64, 48, 0));
    ASSERT_TRUE(fs::exists(tmp)) << ::testing::PrintToString(tree_of(d));
    EXPECT_FALSE(lock_is_free(tmp)) << name;
    // What a later render would do: this one is not stale, it stays.
    EXPECT_EQ(engine::remove_stale_temporaries(d.string(), {name}), 0u);
    EXPECT_TRUE(fs::exists(tmp));
    sink->complete();  // the PNG closed, ffmpeg done: still owned until the rename
    EXPECT_FALSE(lock_is_free(tmp)) << name;
    sink->finish();
    EXPECT_FALSE(fs::exists(tmp));
    EXPECT_TRUE(fs::exists(target));
  }
  EXPECT_EQ(tree_of(d), (std::vector<std::string>{"one.png", "seq", "seq/frame_000000.png", "video.mp4"}));
  EXPECT_TRUE(no_child_processes_left());
  fs::remove_all(d);
}

TEST(FrameSink, StaleTemporariesOfTheTargetGoWhenItsSinkOpens) {
  const fs::path d = fresh_dir("stale");
  std::ofstream(d / "one.png.tmp.4000001") << "a killed render's";
  fs::create_directories(d / "seq.tmp.4000002");
  std::ofstream(d / "seq.tmp.4000002" / "frame_000000.png") << "a killed render's";
  std::ofstream(d / "video.mp4.tmp.4000003") << "a killed render's";
  std::ofstream(d / "other.png.tmp.4000004") << "another target's";
  for (const std::string out : {"one.png", "seq/", "video.mp4"}) {
    auto sink = open_sink((d / out).string(), 16, 16, 10.0);
    sink.reset();
  }
  EXPECT_EQ(tree_of(d), std::vector<std::string>{"other.png.tmp.4000004"});
  fs::remove_all(d);
}

// ffmpeg leads a process group of its own (a terminal's Ctrl-C reaches only ftasim, which stops
// it), has the owned temporary as its fd 3 (it stays owned while ffmpeg writes it, whatever
// happens to ftasim), and is gone once the sink is.
TEST(FrameSink, FfmpegRunsInItsOwnProcessGroupHoldingTheTemporary) {
  const fs::path d = fresh_dir("ffmpeg_group");
  const fs::path tmp = d / ("v.mp4.tmp." + std::to_string(::getpid()));
  {
    auto sink = open_sink((d / "v.mp4").string(), 64, 48, 10.0);
    sink->write(test_frame(64, 48, 0));
    // Its command line shows a moment after posix_spawn returns (the kernel sets it late in exec).
    std::vector<pid_t> ffmpeg;
    for (int i = 0; i < 400 && ffmpeg.empty(); ++i) {
      ffmpeg = processes_naming(tmp.string());
      if (ffmpeg.empty()) ::usleep(5000);
    }
    ASSERT_EQ(ffmpeg.size(), 1u);
    EXPECT_EQ(::getpgid(ffmpeg[0]), ffmpeg[0]);
    EXPECT_NE(::getpgid(ffmpeg[0]), ::getpgrp());
    std::error_code ec;
    EXPECT_EQ(fs::read_symlink(fs::path("/proc") / std::to_string(ffmpeg[0]) / "fd" / "3", ec), tmp) << ec.message();
  }
  EXPECT_TRUE(processes_naming(tmp.string()).empty());
  EXPECT_TRUE(tree_of(d).empty());
  EXPECT_TRUE(no_child_processes_left());
  fs::remove_all(d);
}

// An interrupt while ffmpeg finishes the video: the stop check's exception leaves complete(),
// the sink then stops and reaps ffmpeg and removes the temporary.
TEST(FrameSink, AStopCheckThatThrowsWhileFfmpegFinishesAbandonsTheVideo) {
  const fs::path d = fresh_dir("stop_while_encoding");
  fs::create_directories(d / "bin");
  fs::create_directories(d / "out");
  const fs::path fake = d / "bin" / "ffmpeg";
  // Takes its input, then takes its time: as a long video's last frames do.
  std::ofstream(fake) << "#!/bin/sh\n"
                         "case \"$*\" in *-encoders*) echo ' V....D libx264              fake'; exit 0;; esac\n"
                         "/bin/cat > /dev/null\n"
                         "exec /bin/sleep 30\n";
  fs::permissions(fake, fs::perms::owner_all);
  struct Stop {};
  int checks = 0;
  bool stopped = false;
  {
    const ScopedPath path((d / "bin").string());
    auto sink = open_sink((d / "out" / "v.mp4").string(), 64, 48, 10.0, [&] {
      if (++checks == 3) throw Stop{};
    });
    for (int i = 0; i < 5; ++i) sink->write(test_frame(64, 48, i));
    try {
      sink->complete();
    } catch (const Stop&) {
      stopped = true;
    }
  }
  EXPECT_TRUE(stopped);
  EXPECT_EQ(checks, 3);
  EXPECT_TRUE(tree_of(d / "out").empty()) << ::testing::PrintToString(tree_of(d / "out"));
  EXPECT_TRUE(no_child_processes_left());  // the fake was killed and reaped, not left to sleep
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::render
