// The parts of one module, each a point mass, thin rod or solid box placed as PHYSICS.md 1b says.
#pragma once

#include <string>
#include <vector>

#include "assembly/mass_properties.h"
#include "assembly/module_spec.h"

namespace ftasim::assembly {

struct Part {
  std::string name;     // e.g. "motor 2", "tube 13", "battery"
  MassProperties body;  // in the module's body frame (origin at its centroid)
};

// Every part of the module; the latch hardware (split over the four vertices) only when `with_latch`.
std::vector<Part> module_parts(const ModuleSpec& spec, bool with_latch);

// The module's composite mass properties about its own centre of mass, body frame.
MassProperties module_mass_properties(const ModuleSpec& spec, bool with_latch);

}  // namespace ftasim::assembly
