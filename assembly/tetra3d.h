// The 3D-Tetracopter (PHYSICS.md section 7): one tetrahedron with a rotor on each face; which of its 4^4 rotor configurations can hover, in classes, with their ideal lift.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "assembly/module_spec.h"

namespace ftasim::assembly {

// Rotor i sits at the centre of face i (the face opposite vertex p_{i+1}), its axis the face's
// normal. `outward[i]`: +1 when its thrust points out of the tetrahedron (it pushes air in),
// -1 inward. `spin[i]`: +1 counter-clockwise about its own thrust axis (right-handed), -1
// clockwise; its reaction torque is -spin k_D w^2 along the thrust axis.
struct Tetra3dConfig {
  std::array<int, 4> outward{1, 1, 1, 1};
  std::array<int, 4> spin{1, 1, 1, 1};
  bool operator==(const Tetra3dConfig&) const = default;
};

// Wrench per unit w^2 of each rotor (columns): rows 0..2 force [N], 3..5 torque about the
// centroid [N m], identical rotors of the spec's k_T and k_D at the faces of a tetrahedron of
// the module's edge (2a). The bearing friction k_F w, linear in w, is left out (as the
// allocator's effectiveness leaves it out).
Eigen::Matrix<double, 6, 4> tetra3d_wrench(const ModuleSpec& spec, const Tetra3dConfig& c);

struct Tetra3dEquilibrium {
  bool zero_torque = false;  // some non-zero F >= 0 gives zero net torque (an LP)
  bool usable = false;       // and then a net thrust to hold against gravity
  // The largest net thrust with zero torque and every rotor at most its full thrust, over one
  // rotor's full thrust, and the rotor thrusts (fractions of full) that give it; exact (the
  // maximum of a convex function over the polytope is at one of its vertices, all enumerated).
  double lift_over_rotor_thrust = 0.0;
  std::array<double, 4> thrust_fraction{0, 0, 0, 0};
  Eigen::Vector3d hover_axis_body = Eigen::Vector3d::Zero();  // the net thrust's direction: body up in hover
};

Tetra3dEquilibrium tetra3d_equilibrium(const ModuleSpec& spec, const Tetra3dConfig& c);

// The 256 configurations: configuration k has outward[i] = +1 when bit i of k is set and
// spin[i] = +1 when bit 4 + i is.
Tetra3dConfig tetra3d_config(int k);

struct Tetra3dClass {
  std::string name;           // e.g. "3 out, 1 in"
  int outward_rotors = 0;
  int members = 0;            // usable configurations in it
  Tetra3dConfig representative;  // its least configuration number
  Tetra3dEquilibrium equilibrium;
};

struct Tetra3dReport {
  int configurations = 256;
  int zero_torque = 0;
  int usable = 0;
  std::vector<Tetra3dClass> classes;  // of the usable ones, under the tetrahedron's twelve rotations and the mirror of all spins
};

Tetra3dReport tetra3d_report(const ModuleSpec& spec);

}  // namespace ftasim::assembly
