// Frame sinks: one PNG, a numbered PNG sequence, or ffmpeg fed raw RGB on a pipe; all staged, then renamed.
#include "tools/render/frame_sink.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "engine/atomic_output.h"
#include "engine/temporary_file.h"
#include "tools/render/fd_write.h"
#include "tools/render/png_file.h"

extern char** environ;

namespace ftasim::render {

RenderOutputError::RenderOutputError(const std::string& path, const std::string& problem)
    : std::runtime_error(path + ": " + problem), path_(path) {}

FrameSink::~FrameSink() = default;

namespace {

namespace fs = std::filesystem;

std::string errno_text(int err) { return std::strerror(err); }

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

bool ends_with_slash(const std::string& path) { return !path.empty() && path.back() == '/'; }

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// As write_all, but a reader that has gone (ffmpeg exited) gives EPIPE instead of a SIGPIPE that
// would kill the process. SIGPIPE from write() is sent to the writing thread, so blocking it in
// this thread alone and taking back the one this write raised leaves the process's handling of
// SIGPIPE as it was.
int write_all_without_sigpipe(int fd, const std::uint8_t* bytes, std::size_t size) {
  sigset_t sigpipe_only, old_mask, pending;
  sigemptyset(&sigpipe_only);
  sigaddset(&sigpipe_only, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &sigpipe_only, &old_mask);
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
  const int err = write_all(fd, bytes, size);
  if (err == EPIPE && !was_pending) {
    const timespec no_wait{};
    while (sigtimedwait(&sigpipe_only, nullptr, &no_wait) < 0 && errno == EINTR) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  return err;
}

void check_size(const std::string& out_path, int width, int height) {
  // 16384 px a side: the most encode_png takes, and far past any render.
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw RenderOutputError(out_path, "frame size " + size_text(width, height) +
                                          " not supported (each side 1 to 16384 pixels)");
}

// The folder that will hold `target` must exist; whether it is writable is found by creating the
// temporary in it, which also holds for root and read-only mounts, where access() would not.
void check_parent_folder(const std::string& out_path, const fs::path& target) {
  fs::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  const fs::file_status st = fs::status(parent, ec);
  if (!fs::exists(st)) throw RenderOutputError(out_path, "folder " + parent.string() + " does not exist");
  if (!fs::is_directory(st)) throw RenderOutputError(out_path, parent.string() + " is not a folder");
}

std::string cannot_create_text(const fs::path& target, int err) {
  fs::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  return "cannot write in folder " + parent.string() + ": " + errno_text(err);
}

// A failure of engine::AtomicOutput before the commit, in the renderer's words for `out_path`.
[[noreturn]] void throw_render_error(const std::string& out_path, const engine::AtomicOutputError& e) {
  using Step = engine::AtomicOutputError::Step;
  switch (e.step()) {
    case Step::Create:
      throw RenderOutputError(out_path, cannot_create_text(e.target(), e.error()));
    case Step::Open:
      throw RenderOutputError(out_path, "cannot open its temporary folder: " + errno_text(e.error()));
    case Step::Duplicate:
      throw RenderOutputError(out_path, "cannot hold the temporary: " + errno_text(e.error()));
    case Step::Lock:
    case Step::Commit:
      break;
  }
  throw RenderOutputError(out_path, e.what());
}

// The temporary of `target` (a file, or a sequence's folder) for `out_path`, made and owned by
// engine::AtomicOutput (an flock held until the commit or the removal). Nothing is left on failure.
engine::AtomicOutput create_owned(const std::string& out_path, const fs::path& target, engine::AtomicOutput::Kind kind) {
  try {
    return engine::AtomicOutput(target.string(), kind);
  } catch (const engine::AtomicOutputError& e) {
    throw_render_error(out_path, e);
  }
}

// A descriptor of the owned temporary file to write and close, the lock staying with `out`.
int writer_for(const std::string& out_path, const engine::AtomicOutput& out) {
  try {
    return out.duplicate_fd();
  } catch (const engine::AtomicOutputError& e) {
    throw_render_error(out_path, e);
  }
}

// Removes what killed renders left of this target: "<name>.tmp.<pid>" beside it that no live
// process owns (engine/temporary_file.h).
void remove_stale(const fs::path& target) {
  const fs::path parent = target.parent_path();
  engine::remove_stale_temporaries(parent.empty() ? "." : parent.string(), {target.filename().string()});
}

void check_frame(const std::string& out_path, const Image& frame, int width, int height) {
  if (frame.width != width || frame.height != height)
    throw RenderOutputError(out_path, "frame is " + size_text(frame.width, frame.height) + ", the output is " +
                                          size_text(width, height));
  if (frame.rgb.size() != std::size_t(width) * std::size_t(height) * 3)
    throw RenderOutputError(out_path, "frame holds " + std::to_string(frame.rgb.size()) + " bytes, not " +
                                          size_text(width, height) + "x3");
}

// ---- one PNG --------------------------------------------------------------------------------

// The last step of a one-file sink: its completed temporary committed onto the target.
void commit_into_place(engine::AtomicOutput& out, const std::string& path, bool completed) {
  if (!completed) throw RenderOutputError(path, "cannot be completed after an earlier error");
  try {
    out.commit();
  } catch (const engine::AtomicOutputError& e) {
    throw RenderOutputError(path, "cannot rename into place: " + errno_text(e.error()));
  }
}

class PngFileSink final : public FrameSink {
 public:
  // Made now so that an unwritable folder fails before any frame is rendered.
  PngFileSink(std::string path, int width, int height)
      : path_(std::move(path)), out_(create_owned(path_, path_, engine::AtomicOutput::Kind::File)), width_(width),
        height_(height), fd_(writer_for(path_, out_)) {}
  ~PngFileSink() override {
    if (fd_ >= 0) ::close(fd_);
    // out_ goes next: the temporary removed unless committed, then the lock given up.
  }

  void write(const Image& frame) override {
    if (completed_) throw std::logic_error(path_ + ": frame written after finish()");
    if (written_) throw RenderOutputError(path_, "a .png output holds one frame; give DIR/ or x.mp4 for more");
    check_frame(path_, frame, width_, height_);
    const std::vector<std::uint8_t> bytes = encode_png(frame, path_);
    if (const int err = write_all(fd_, bytes.data(), bytes.size()); err != 0)
      throw RenderOutputError(path_, "cannot write: " + errno_text(err));
    written_ = true;
  }

  void complete() override {
    if (completed_) return;
    completed_ = true;
    if (!written_) throw RenderOutputError(path_, "no frame was rendered");
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw RenderOutputError(path_, "cannot write: " + errno_text(errno));
    complete_ok_ = true;
  }

  void finish() override {
    if (finished_) return;
    complete();
    finished_ = true;
    commit_into_place(out_, path_, complete_ok_);
  }

 private:
  std::string path_;
  engine::AtomicOutput out_;  // holds the ownership until the commit
  int width_, height_;
  int fd_ = -1;  // written to (a duplicate of out_'s); closed by complete()
  bool written_ = false, completed_ = false, complete_ok_ = false, finished_ = false;
};

// ---- numbered PNG sequence ------------------------------------------------------------------

class PngSequenceSink final : public FrameSink {
 public:
  // `dir` has no trailing '/'; `out_path` is what the user gave, for messages.
  // A leftover folder of this pid is stale (open_sink removed it unless a live process owns it):
  // making the folder then fails rather than write into someone else's frames.
  PngSequenceSink(std::string out_path, const fs::path& dir, int width, int height)
      : out_path_(std::move(out_path)), out_(create_owned(out_path_, dir, engine::AtomicOutput::Kind::Folder)),
        tmp_dir_(out_.temporary()), width_(width), height_(height) {}

  void write(const Image& frame) override {
    if (completed_) throw std::logic_error(out_path_ + ": frame written after finish()");
    check_frame(out_path_, frame, width_, height_);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", frames_);
    const std::vector<std::uint8_t> bytes = encode_png(frame, out_path_);
    // No temporary per file: the whole folder is the temporary until finish().
    const std::string file = (tmp_dir_ / name).string();
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw RenderOutputError(out_path_, "cannot write " + std::string(name) + ": " + errno_text(errno));
    int err = write_all(fd, bytes.data(), bytes.size());
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) throw RenderOutputError(out_path_, "cannot write " + std::string(name) + ": " + errno_text(err));
    ++frames_;
  }

  void complete() override {
    completed_ = true;
    if (frames_ == 0) throw RenderOutputError(out_path_, "no frame was rendered");
  }

  void finish() override {
    if (finished_) return;
    complete();
    finished_ = true;
    // The folder moves in whole, replacing the target if it is an empty folder; one that gained
    // files while rendering makes it fail with ENOTEMPTY, and nothing is mixed.
    try {
      out_.commit();
    } catch (const engine::AtomicOutputError& e) {
      throw RenderOutputError(out_path_, "cannot move the frames into place: " + errno_text(e.error()));
    }
  }

 private:
  std::string out_path_;
  engine::AtomicOutput out_;  // the temporary folder, owned until the commit, removed unless committed
  fs::path tmp_dir_;
  int width_, height_;
  int frames_ = 0;
  bool completed_ = false, finished_ = false;
};

// ---- MP4 through ffmpeg -----------------------------------------------------------------------

struct FfmpegInfo {
  bool runs = false;
  bool has_libx264 = false;
};

// The first executable `name` on PATH (execvp's default search path when PATH is unset).
std::optional<std::string> find_on_path(const std::string& name) {
  const char* env = std::getenv("PATH");
  const std::string path_list = env ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= path_list.size()) {
    std::size_t end = path_list.find(':', begin);
    if (end == std::string::npos) end = path_list.size();
    const std::string folder = path_list.substr(begin, end - begin);
    begin = end + 1;
    if (folder.empty()) continue;  // an empty entry (the current folder in old shells) is not searched
    const std::string candidate = folder + "/" + name;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return std::nullopt;
}

// Starts `exe args...` with the given fds as its stdin, stdout and stderr (-1: /dev/null), and
// `fd3` as its descriptor 3 (-1: none), with SIGPIPE at its default and no signals blocked
// whatever this process does, in a process group of its own: a terminal's Ctrl-C goes to the
// foreground group, ftasim's, and ftasim stops the child itself. No shell is involved, so paths
// with spaces or quotes pass as they are. Returns the pid, or -1 with errno set.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, int stdin_fd, int stdout_fd, int stderr_fd,
            int fd3 = -1) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const int targets[3] = {0, 1, 2};
  const int sources[3] = {stdin_fd, stdout_fd, stderr_fd};
  for (int i = 0; i < 3; ++i) {
    if (sources[i] >= 0)
      posix_spawn_file_actions_adddup2(&actions, sources[i], targets[i]);
    else
      posix_spawn_file_actions_addopen(&actions, targets[i], "/dev/null", i == 0 ? O_RDONLY : O_WRONLY, 0);
  }
  // Last, so that it cannot overwrite a source of the three above; dup2 clears close-on-exec.
  if (fd3 >= 0) posix_spawn_file_actions_adddup2(&actions, fd3, 3);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, sigpipe_only;
  sigemptyset(&none);
  sigemptyset(&sigpipe_only);
  sigaddset(&sigpipe_only, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &sigpipe_only);
  posix_spawnattr_setpgroup(&attr, 0);  // a new group, led by the child
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, exe.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (err != 0) {
    errno = err;
    return -1;
  }
  return pid;
}

// Waits for pid; its wait status, or -1 if it cannot be waited for (e.g. SIGCHLD ignored).
int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

// As wait_for, but calling `check` every 5 ms while pid runs; `check` may throw, and then pid is
// still running (the caller stops and reaps it). Without a check, a plain wait.
int wait_checking(pid_t pid, const std::function<void()>& check) {
  if (!check) return wait_for(pid);
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return status;
    if (done < 0 && errno != EINTR) return -1;
    check();
    const timespec pause{0, 5'000'000};
    ::nanosleep(&pause, nullptr);
  }
}

// Runs `ffmpeg -encoders` once per executable: whether it runs, and whether it has libx264
// (Debian's has; a minimal build may not, and then MP4s are MPEG-4 part 2).
FfmpegInfo probe_ffmpeg(const std::string& exe) {
  static std::mutex mutex;
  static std::map<std::string, FfmpegInfo> known;
  std::lock_guard lock(mutex);
  if (const auto it = known.find(exe); it != known.end()) return it->second;

  FfmpegInfo info;
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return info;  // not cached: may work next time
  const pid_t pid = spawn(exe, {"-hide_banner", "-nostdin", "-encoders"}, -1, out[1], -1);
  ::close(out[1]);
  if (pid < 0) {
    ::close(out[0]);
    known[exe] = info;
    return info;
  }
  std::string listing;
  char chunk[4096];
  for (;;) {
    const ssize_t n = ::read(out[0], chunk, sizeof chunk);
    if (n > 0) {
      listing.append(chunk, std::size_t(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(out[0]);
  const int status = wait_for(pid);
  info.runs = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  info.has_libx264 = info.runs && listing.find(" libx264 ") != std::string::npos;
  known[exe] = info;
  return info;
}

std::string fps_text(double fps) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, fps);  // shortest exact form: 30, 29.97
  return ec == std::errc() ? std::string(buf, end) : std::to_string(fps);
}

// The last non-empty line of what ffmpeg wrote to its stderr file (at most its last 4 KiB).
std::string last_line_of(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size <= 0) return "";
  const off_t size = st.st_size;
  const off_t from = size > 4096 ? size - 4096 : 0;
  std::string text(std::size_t(size - from), '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), from);
  if (n <= 0) return "";
  text.resize(std::size_t(n));
  std::replace(text.begin(), text.end(), '\r', '\n');
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  const std::size_t start = text.find_last_of('\n');
  return start == std::string::npos ? text : text.substr(start + 1);
}

class Mp4Sink final : public FrameSink {
 public:
  Mp4Sink(std::string path, const std::string& ffmpeg, bool has_libx264, int width, int height, double fps,
          std::function<void()> stop_check)
      : path_(std::move(path)), width_(width), height_(height), stop_check_(std::move(stop_check)) {
    try {
      start(ffmpeg, has_libx264, fps);
    } catch (...) {  // a constructor that throws runs no destructor
      release();
      throw;
    }
  }

  ~Mp4Sink() override { release(); }

  void write(const Image& frame) override {
    if (completed_) throw std::logic_error(path_ + ": frame written after finish()");
    check_frame(path_, frame, width_, height_);
    if (write_fd_ < 0) throw RenderOutputError(path_, "ffmpeg has already failed");
    const int err = write_all_without_sigpipe(write_fd_, frame.rgb.data(), frame.rgb.size());
    if (err == 0) {
      ++frames_;
      return;
    }
    // EPIPE: ffmpeg has exited; its own message says why.
    ::close(write_fd_);
    write_fd_ = -1;
    const int status = wait_for(pid_);
    pid_ = -1;
    throw RenderOutputError(path_, ffmpeg_failure(status, "cannot send a frame to ffmpeg: " + errno_text(err)));
  }

  void complete() override {
    if (completed_) return;
    completed_ = true;
    if (frames_ == 0) throw RenderOutputError(path_, "no frame was rendered");
    if (write_fd_ < 0) throw RenderOutputError(path_, "ffmpeg has already failed");
    ::close(write_fd_);  // end of input: ffmpeg encodes what is left and writes the file
    write_fd_ = -1;
    // An interrupt while ffmpeg finishes throws out of here; release() then kills and reaps it.
    const int status = wait_checking(pid_, stop_check_);
    pid_ = -1;
    if (status < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw RenderOutputError(path_, ffmpeg_failure(status, "ffmpeg failed"));
    complete_ok_ = true;
  }

  void finish() override {
    if (finished_) return;
    complete();
    finished_ = true;
    commit_into_place(*out_, path_, complete_ok_);  // ownership kept until the rename was done
  }

 private:
  void start(const std::string& ffmpeg, bool has_libx264, double fps) {
    // Created and owned now so that an unwritable folder fails before rendering (ffmpeg opens its
    // output only once the first frame has arrived), and so that it is owned from the start:
    // ffmpeg gets the owning descriptor as its fd 3, so the temporary stays owned while ffmpeg
    // writes it even if this process is killed; it becomes stale when both have gone.
    out_.emplace(create_owned(path_, path_, engine::AtomicOutput::Kind::File));

    // ffmpeg's stderr goes to an unlinked temporary file: nothing to clean up, it cannot fill a
    // pipe and stall ffmpeg, and its last line is the reason of a failure.
    log_ = std::tmpfile();
    if (!log_) throw RenderOutputError(path_, "cannot create a file for ffmpeg's messages: " + errno_text(errno));
    ::fcntl(fileno(log_), F_SETFD, FD_CLOEXEC);

    int frames[2];
    if (::pipe2(frames, O_CLOEXEC) != 0) throw RenderOutputError(path_, "cannot create a pipe: " + errno_text(errno));
    // A 1 MiB pipe (64 KiB by default) lets a frame go over in a few large writes; the call may be
    // refused (fs.pipe-max-size), and then the default is only slower.
    ::fcntl(frames[1], F_SETPIPE_SZ, 1 << 20);

    // libx264 runs its own threads; half the cores leaves the rest to the renderer (llvmpipe
    // draws on the CPU), which produces the frames that ffmpeg waits for.
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::string threads = std::to_string(std::max(1u, cores / 2));
    std::vector<std::string> args = {"-hide_banner", "-nostdin", "-nostats", "-loglevel", "error", "-y",
                                     "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size_text(width_, height_),
                                     "-r", fps_text(fps), "-i", "-"};
    if (has_libx264) {
      args.insert(args.end(), {"-c:v", "libx264", "-preset", "veryfast", "-crf", "20"});
    } else {
      args.insert(args.end(), {"-c:v", "mpeg4", "-q:v", "3"});  // MPEG-4 part 2 has no CRF; q 3 is near-transparent
    }
    // "file:" and an absolute path: ffmpeg would read "-x.mp4" as an option and "a:b.mp4" as a protocol.
    const std::string output = "file:" + fs::absolute(out_->temporary()).string();
    args.insert(args.end(), {"-pix_fmt", "yuv420p", "-threads", threads, "-f", "mp4", output});
    pid_ = spawn(ffmpeg, args, frames[0], -1, fileno(log_), out_->fd());
    const int spawn_err = errno;
    ::close(frames[0]);
    write_fd_ = frames[1];
    if (pid_ < 0) throw RenderOutputError(path_, "cannot start " + ffmpeg + ": " + errno_text(spawn_err));
  }

  // Everything the sink holds, given back: the pipe closed, ffmpeg stopped, the temporary removed
  // unless committed.
  void release() {
    if (write_fd_ >= 0) ::close(write_fd_);
    if (pid_ > 0) {
      // Unfinished: stop ffmpeg now rather than let it encode what it has, then reap it before
      // removing its output so that it cannot write the file again.
      ::kill(pid_, SIGKILL);
      wait_for(pid_);
    }
    out_.reset();  // after ffmpeg: removed unless committed, then the lock given up
    if (log_) std::fclose(log_);
    write_fd_ = -1;
    pid_ = -1;
    log_ = nullptr;
  }

  std::string ffmpeg_failure(int status, const std::string& fallback) const {
    const std::string line = last_line_of(fileno(log_));
    if (!line.empty()) return "ffmpeg failed: " + line;
    if (status >= 0 && WIFEXITED(status)) return "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status));
    if (status >= 0 && WIFSIGNALED(status)) return "ffmpeg was killed by signal " + std::to_string(WTERMSIG(status));
    return fallback;
  }

  std::string path_;
  int width_, height_;
  std::function<void()> stop_check_;
  std::FILE* log_ = nullptr;
  int write_fd_ = -1;
  std::optional<engine::AtomicOutput> out_;  // the temporary, its fd holding the flock; ffmpeg's fd 3 shares it
  pid_t pid_ = -1;
  int frames_ = 0;
  bool completed_ = false, complete_ok_ = false, finished_ = false;
};

}  // namespace

SinkKind sink_kind_of(const std::string& out_path) {
  if (out_path.empty()) throw RenderOutputError("--out", "no output path given");
  if (ends_with_slash(out_path)) return SinkKind::PngSequence;
  // A device, FIFO or socket is never replaced by a rename (as root, /dev/null would be).
  struct stat st {};
  if (::stat(out_path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
    const char* kind = S_ISCHR(st.st_mode)    ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw RenderOutputError(out_path, std::string("is ") + kind +
                                          ", not a file or folder: give x.png (one frame), DIR/ (numbered PNGs) or "
                                          "x.mp4 (video)");
  }
  std::error_code ec;
  const bool is_folder = fs::is_directory(out_path, ec);
  const std::string ext = lower_extension(out_path);
  if (ext == ".png" || ext == ".mp4") {
    if (is_folder)
      throw RenderOutputError(out_path, "is a folder; a " + ext +
                                            " output is one file (end the path with '/' for numbered PNGs in it)");
    return ext == ".png" ? SinkKind::Png : SinkKind::Mp4;
  }
  if (is_folder) return SinkKind::PngSequence;
  throw RenderOutputError(out_path, "unknown output kind: give x.png (one frame), DIR/ (numbered PNGs) or x.mp4 (video)");
}

std::unique_ptr<FrameSink> open_sink(const std::string& out_path, int width, int height, double fps,
                                     std::function<void()> stop_check) {
  const SinkKind kind = sink_kind_of(out_path);
  check_size(out_path, width, height);
  switch (kind) {
    case SinkKind::Png:
      check_parent_folder(out_path, out_path);
      remove_stale(out_path);
      return std::make_unique<PngFileSink>(out_path, width, height);
    case SinkKind::PngSequence: {
      std::string trimmed = out_path;
      while (trimmed.size() > 1 && trimmed.back() == '/') trimmed.pop_back();
      // Absolute, without "." or "..", and with symbolic links resolved, so that the temporary is a
      // true sibling of the folder the frames land in ("frames/." would otherwise put it inside the
      // target, and a link to a folder could not be replaced by a rename).
      std::error_code canonical_ec;
      fs::path dir = fs::weakly_canonical(fs::absolute(trimmed), canonical_ec);
      if (canonical_ec) throw RenderOutputError(out_path, "cannot resolve the path: " + canonical_ec.message());
      if (!dir.has_filename()) dir = dir.parent_path();
      if (dir == dir.root_path()) throw RenderOutputError(out_path, "cannot render into the root folder");
      check_parent_folder(out_path, dir);
      std::error_code ec;
      const fs::file_status st = fs::status(dir, ec);
      if (fs::exists(st)) {
        if (!fs::is_directory(st)) throw RenderOutputError(out_path, "exists and is not a folder");
        if (!fs::is_empty(dir, ec) || ec)
          throw RenderOutputError(out_path, "folder already holds files; give a new or empty folder "
                                            "(old and new frames are never mixed)");
      }
      remove_stale(dir);
      return std::make_unique<PngSequenceSink>(out_path, dir, width, height);
    }
    case SinkKind::Mp4: {
      if (width % 2 != 0 || height % 2 != 0)
        throw RenderOutputError(out_path, "frame size " + size_text(width, height) +
                                              " is odd; MP4 (H.264, yuv420p) needs an even width and height");
      if (!std::isfinite(fps) || fps <= 0)
        throw RenderOutputError(out_path, "frame rate " + fps_text(fps) + " fps is not positive");
      check_parent_folder(out_path, out_path);
      const std::optional<std::string> ffmpeg = find_on_path("ffmpeg");
      const FfmpegInfo info = ffmpeg ? probe_ffmpeg(*ffmpeg) : FfmpegInfo{};
      if (!info.runs)
        throw RenderOutputError(out_path, std::string(ffmpeg ? "ffmpeg on PATH does not run" : "ffmpeg not found on PATH") +
                                              ": install Debian's ffmpeg (apt-get install ffmpeg) or give x.png or "
                                              "DIR/ for PNG output");
      remove_stale(out_path);
      return std::make_unique<Mp4Sink>(out_path, *ffmpeg, info.has_libx264, width, height, fps, std::move(stop_check));
    }
  }
  throw std::logic_error("open_sink: unknown SinkKind");
}

bool ffmpeg_available() {
  const std::optional<std::string> ffmpeg = find_on_path("ffmpeg");
  return ffmpeg && probe_ffmpeg(*ffmpeg).runs;
}

}  // namespace ftasim::render
