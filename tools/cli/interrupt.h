// Interrupts (SIGINT, SIGTERM, SIGHUP) as a request to stop: noted by a handler, acted on at the next check point.
#pragma once

#include <csignal>
#include <stdexcept>
#include <string>

namespace ftasim::cli {

// Thrown at a check point once a stop was asked for. Unwinding removes every temporary (their
// owners' destructors do), and main() prints one line and exits 128 + the signal's number.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal_number);
  int signal_number() const { return signal_; }
  int exit_code() const { return 128 + signal_; }

 private:
  int signal_;
};

// From here on SIGINT, SIGTERM and SIGHUP only note that a stop was asked for (the long verbs,
// `run` and `render`, call it before they write anything). SIGPIPE is ignored: a closed pipe is
// an error where it happens.
void catch_interrupts();

// The signal that asked for a stop, 0 when none has.
int interrupt_signal();

// Throws Interrupted when a stop was asked for. Cheap: one relaxed atomic load.
void stop_if_interrupted();

// While one lives, the interrupt signals wait (blocked): for the few renames that commit a run's
// outputs, so that a folder is left either as it was or with the whole new run, never half.
class InterruptsHeld {
 public:
  InterruptsHeld();
  ~InterruptsHeld();
  InterruptsHeld(const InterruptsHeld&) = delete;
  InterruptsHeld& operator=(const InterruptsHeld&) = delete;

 private:
  sigset_t previous_;
};

}  // namespace ftasim::cli
