// FTASIM_DEMAND's failure path: one line naming the invariant, then abort.
#include "engine/demand.h"

#include <cstdio>
#include <cstdlib>

namespace ftasim::engine {

void broken_invariant(const char* what, const char* file, int line) noexcept {
  // stdio, not iostream or fmt: nothing here may allocate or throw (the heap may be what broke).
  std::fprintf(stderr, "ftasim: broken invariant: %s (%s:%d)\n", what, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace ftasim::engine
