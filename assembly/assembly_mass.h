// Composite mass properties of an n-assembly, summed from its modules by the parallel-axis theorem.
#pragma once

#include <span>

#include "assembly/ids.h"
#include "assembly/mass_properties.h"
#include "assembly/module_spec.h"

namespace ftasim::assembly {

// A point mass fixed at one vertex (0..3, direction p_1..p_4) of one module.
struct VertexMass {
  ModuleId module;
  int vertex = 3;
  double mass_kg = 0.0;
};

struct AssemblyMass {
  int level = 0;
  std::int64_t modules = 0;
  bool latch = false;       // whether the modules carry latch hardware
  MassProperties module;    // one module: com relative to its centroid, inertia about its com
  MassProperties total;     // com relative to the assembly's geometric centre, inertia about it, world axes
};

// All modules in their slots at zero attitude, plus any point masses.
AssemblyMass assembly_mass(const ModuleSpec& spec, int level, std::span<const VertexMass> extra = {});

}  // namespace ftasim::assembly
