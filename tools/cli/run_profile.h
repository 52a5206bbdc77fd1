// profile.json of `ftasim run --profile`: the run's wall times, and the stage table printed from the same numbers.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "engine/simulation.h"
#include "engine/stage_profile.h"

namespace ftasim::cli {

// profile.json of a finished run (docs/outputs.md#profilejson): `stages` holds the simulation's
// stage timers with the recording's added, `wall_s` the run's wall time from its outputs opened
// to its last step done. Wall times live here only, so that the other outputs stay reproducible.
nlohmann::json run_profile(const engine::Simulation& sim, const engine::StageProfile& stages, double wall_s);

// The stage table that `ftasim run --profile` prints, read from a run_profile() object so that the
// screen and the file can never disagree.
std::string profile_table(const nlohmann::json& profile);

}  // namespace ftasim::cli
