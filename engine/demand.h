// FTASIM_DEMAND: an invariant checked in every build (Release too), stopping the program with the invariant's name.
#pragma once

namespace ftasim::engine {

// Prints "ftasim: broken invariant: <what> (<file>:<line>)" on stderr and aborts. A broken
// invariant is a bug in ftasim, never bad input (which is an error with a message and exit 2) nor a
// runtime condition of a flight (a status and an event): going on would write wrong outputs.
[[noreturn]] void broken_invariant(const char* what, const char* file, int line) noexcept;

}  // namespace ftasim::engine

// Unlike assert, not compiled out by NDEBUG: the checks named here are cheap next to what they guard.
#define FTASIM_DEMAND(condition, what)                                                 \
  do {                                                                                 \
    if (!(condition)) [[unlikely]]                                                     \
      ::ftasim::engine::broken_invariant(what, __FILE__, __LINE__);                    \
  } while (false)
