// The digests of the scenario sections a run continued from a saved state must share with the run that saved it.
#pragma once

#include "engine/scenario.h"
#include "engine/state_file.h"

namespace ftasim::scenario {

// module, assembly, initial, payloads, controller, docking and sim without duration_s and seed,
// in that order: each the FNV-1a hash of its resolved YAML (scenario_writer.h, every default
// written out), so that the same values give the same digest however the file spells them.
engine::ScenarioSections scenario_sections(const Scenario& scenario);

}  // namespace ftasim::scenario
