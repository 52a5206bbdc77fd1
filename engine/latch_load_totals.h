// LatchLoadTotals: the latch loads' running totals over a run (summary.json's keys), kept in a saved state so that a continued run's summary is the whole run's.
#pragma once

#include <cstdint>

namespace ftasim::engine {

struct LatchLoadTotals {
  std::int64_t solves = 0;  // body solves
  // The largest latch force, member force and residual so far; NaN once a non-finite load was met.
  double max_latch_N = 0.0, max_member_N = 0.0, max_residual_N = 0.0;
};

template <class V>
void visit_fields(V& v, LatchLoadTotals& t) {
  v(t.solves);
  v(t.max_latch_N);
  v(t.max_member_N);
  v(t.max_residual_N);
}

}  // namespace ftasim::engine
