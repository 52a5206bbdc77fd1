// Interrupts as a request to stop: the handler, the check point and the held section.
#include "tools/cli/interrupt.h"

#include <atomic>
#include <cstring>

#include <signal.h>

namespace ftasim::cli {

namespace {

std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch a lock-free atomic");

extern "C" void note_signal(int signal_number) {
  int none = 0;
  g_signal.compare_exchange_strong(none, signal_number, std::memory_order_relaxed);  // the first one counts
}

sigset_t interrupt_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

const char* signal_name(int s) {
  switch (s) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

}  // namespace

Interrupted::Interrupted(int signal_number)
    : std::runtime_error(std::string("interrupted by ") + signal_name(signal_number) +
                         ": stopped, nothing written, temporaries removed"),
      signal_(signal_number) {}

void catch_interrupts() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = note_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and writes in progress go on; the loops check the flag
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
  struct sigaction ignore;
  std::memset(&ignore, 0, sizeof ignore);
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

void stop_if_interrupted() {
  if (const int s = interrupt_signal()) throw Interrupted(s);
}

InterruptsHeld::InterruptsHeld() {
  const sigset_t set = interrupt_set();
  pthread_sigmask(SIG_BLOCK, &set, &previous_);
}

InterruptsHeld::~InterruptsHeld() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

}  // namespace ftasim::cli
