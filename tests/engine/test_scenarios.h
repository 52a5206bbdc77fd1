// Scenarios the engine tests build in code: one whole n-assembly at rest.
#pragma once

#include "engine/scenario.h"

namespace ftasim::engine::testing {

// A level-`level` target flown as one assembled body at the origin, every other key its default.
inline scenario::Scenario scenario_of_level(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody b;
  b.level = level;
  s.initial = {b};
  return s;
}

}  // namespace ftasim::engine::testing
