// FTASIM_DEMAND: an invariant checked in every build (Release too), stopping the program with the invariant's name.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace ftasim::engine {

// Prints "ftasim: broken invariant: <what> (<file>:<line>)" on stderr and aborts. A broken
// invariant is a bug in ftasim, never bad input (which is an error with a message and exit 2) nor a
// runtime condition of a flight (a status and an event): going on would write wrong outputs.
// Inline, so that the Bullet adapter checks its ids with it too (it links nothing of the engine).
[[noreturn]] inline void broken_invariant(const char* what, const char* file, int line) noexcept {
  // stdio, not iostream or fmt: nothing here may allocate or throw (the heap may be what broke).
  std::fprintf(stderr, "ftasim: broken invariant: %s (%s:%d)\n", what, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace ftasim::engine

// Unlike assert, not compiled out by NDEBUG: the checks named here are cheap next to what they guard.
#define FTASIM_DEMAND(condition, what)                                                 \
  do {                                                                                 \
    if (!(condition)) [[unlikely]]                                                     \
      ::ftasim::engine::broken_invariant(what, __FILE__, __LINE__);                    \
  } while (false)
