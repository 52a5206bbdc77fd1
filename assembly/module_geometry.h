// The Tetracopter in its own body frame: sizes, vertices and the four rotors.
#pragma once

#include <array>

#include <Eigen/Core>

#include "assembly/module_spec.h"

namespace ftasim::assembly {

struct RotorGeometry {
  Eigen::Vector3d pos_B;   // rotor hub, relative to the module's centroid
  Eigen::Vector3d axis_B;  // thrust direction (body +z for the Tetracopter)
  int spin = 1;            // +1 counter-clockwise seen from above
  double efficiency = 1.0; // fraction of free-air thrust the frame lets through
};

// The body frame's origin is the centroid of the module's tetrahedron (edge 2a), axes as the
// world's at zero attitude (PHYSICS.md 1a).
struct ModuleGeometry {
  double submodule_edge_m = 0;          // a
  double submodule_circumradius_m = 0;  // r_a: the lattice unit of assembly/fractal.h
  double module_edge_m = 0;             // 2a
  double module_circumradius_m = 0;     // 2 r_a
  std::array<Eigen::Vector3d, 4> submodule_centres_B;
  std::array<Eigen::Vector3d, 4> vertices_B;  // the module's own vertices: its docking ports
  std::array<RotorGeometry, 4> rotors;        // index k-1
};

ModuleGeometry module_geometry(const ModuleSpec& spec);

}  // namespace ftasim::assembly
