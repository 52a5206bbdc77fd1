// The rotors of an n-assembly: positions, axes, spins and efficiencies, in flat rotor order.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/ids.h"
#include "assembly/module_spec.h"

namespace ftasim::assembly {

struct Rotor {
  RotorId id;
  Eigen::Vector3d pos_m;   // hub, relative to the assembly's geometric centre, zero attitude
  Eigen::Vector3d axis;    // thrust direction
  int spin = 1;            // +1 counter-clockwise seen from above
  double efficiency = 1.0;
};

// Rotor 4*m + (k-1) is rotor k of module m.
std::vector<Rotor> assembly_rotors(const ModuleSpec& spec, int level);

}  // namespace ftasim::assembly
