// AtomicOutput: the one way an output reaches its target: an owned temporary, renamed into place on commit.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace ftasim::engine {

// A failed step of an AtomicOutput. what() is one line in the engine's words (below, per step);
// step() and error() let a caller that words its messages otherwise (the renderer) say the same
// thing its own way without parsing the text.
class AtomicOutputError : public std::runtime_error {
 public:
  enum class Step {
    Create,     // "<target>: cannot write: <reason>": the temporary cannot be made
    Open,       // "<target>: cannot open its temporary folder: <reason>"
    Lock,       // "<temporary>: cannot lock the temporary: <reason>" (own_temporary's words)
    Duplicate,  // "<target>: cannot write: <reason>": no second descriptor or stream for a writer
    Commit,     // "<target>: cannot rename into place: <reason>"
  };
  AtomicOutputError(Step step, int error, const std::string& target, const std::string& what);
  Step step() const { return step_; }
  int error() const { return error_; }  // the errno of the failure
  const std::string& target() const { return target_; }

 private:
  Step step_;
  int error_;
  std::string target_;
};

// An output that a reader sees whole or not at all. The constructor makes the temporary
// "<target>.tmp.<pid>" beside the target (engine/temporary_file.h) and owns it: its descriptor
// holds an exclusive flock for the object's whole life, so a later run can tell it from a killed
// run's leftover, and writers work on duplicates of that descriptor (closing theirs, and checking
// that close, never gives up the lock). commit() renames the temporary onto the target with one
// rename(2): a file replaces a file, a folder replaces an empty folder; then the lock goes.
// Destroyed without a commit (an error, an interrupt unwinding), it removes the temporary (a
// folder with everything in it) and only then lets the lock go, so that nobody sees it unowned.
//
// No fsync, at any site: the promise is about the process (an error, a signal, SIGKILL), which
// rename(2) keeps on its own; flushing every file and its folder to the disk would add
// milliseconds per output (per frame of a PNG sequence) against power loss, while every output
// of ftasim is deterministic and is made again by running the same command.
class AtomicOutput {
 public:
  enum class Kind { File, Folder };

  // File: created, or emptied if this pid left one, open for writing. Folder: a new folder; a
  // leftover of this pid makes it fail rather than mix frames. Throws AtomicOutputError (Create,
  // Open or Lock), leaving nothing behind.
  AtomicOutput(std::string target, Kind kind);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  // Moving hands the temporary and its lock over; the moved-from object owns nothing.
  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&& other) noexcept;

  const std::string& target() const { return target_; }
  const std::string& temporary() const { return temporary_; }
  // The owning descriptor (File: write-only; Folder: the folder's), -1 once committed or
  // discarded. Handing it to a child process (dup2) shares the lock with the child.
  int fd() const { return fd_; }
  // A new close-on-exec descriptor of the temporary file, and a buffered stream on one ("wb"),
  // for the caller to write and close before commit(); throws AtomicOutputError (Duplicate).
  int duplicate_fd() const;
  std::FILE* open_stream() const;

  // Renames the temporary onto the target; throws AtomicOutputError (Commit), and the temporary
  // stays owned until destruction or discard(). A second commit() is a no-op.
  void commit();
  // What the destructor does, now: the temporary removed unless committed, the lock given up.
  void discard();
  bool committed() const { return committed_; }

 private:
  std::string target_, temporary_;
  Kind kind_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace ftasim::engine
