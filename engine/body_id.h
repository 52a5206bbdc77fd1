// BodyId: the typed, never-reused identity of a simulated body (a free module or a docked group).
#pragma once

#include "engine/stable_id.h"

namespace ftasim::engine {

// A body's generation number: the initial bodies are 0 .. B-1 (their order in the scenario's
// `initial`), and every merge makes a new body with the next number, never reusing one. An id
// kept across a merge therefore names a body that no longer exists, and the simulation's lookup
// refuses it (FTASIM_DEMAND) instead of silently finding whichever body took its index. This is
// what outputs call the body id (timeseries.csv `body`, events' `body` and `bodies`).
using BodyId = StableId<struct BodyTag>;

inline constexpr BodyId kNoBody{};

}  // namespace ftasim::engine
