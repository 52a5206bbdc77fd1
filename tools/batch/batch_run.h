// One run of a batch: its seed, its values drawn in the batch file's order, and the base scenario with them set.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/scenario.h"
#include "tools/batch/batch_file.h"

namespace ftasim::batch {

struct RunInputs {
  std::int64_t index = 0;
  std::uint64_t seed = 0;                                // run_seed(batch seed, index): also the scenario's sim.seed
  std::vector<std::pair<std::string, Sample>> values;    // each concrete key path and its value, in draw order
  scenario::Scenario scenario;                           // the base with the values set, loaded and checked
};

// Run `index`'s inputs. The base is the base scenario's resolved file, with uncertainty.modules
// written out for every module (the target's and the spares listed), and `wind`, when a key
// names them; each
// vary entry's [*] expanded over the lists there, one draw per concrete path; sim.seed set to
// the run's seed (before the values, so a key may still set it). ScenarioError when a drawn
// value does not fit its key (the run fails with it).
RunInputs run_inputs(const BatchFile& batch, std::int64_t index);

}  // namespace ftasim::batch
