// Merging two bodies that latch into one rigid body: the group they form, its pose and momentum-preserving velocities.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/fractal.h"
#include "engine/body_model.h"
#include "engine/body_state.h"
#include "engine/scenario.h"

namespace ftasim::engine {

struct MergeResult {
  BodyModel model;  // the smallest fractal group holding both bodies' modules, those modules present
  BodyState state;  // attitude of a; com where a's modules stay put; velocities from the momenta
  // Rigid-body momenta of the two bodies before and of the merged body after, world frame,
  // angular about the world origin. Rotor spin is not in them (see merge_bodies).
  Eigen::Vector3d linear_momentum_before_kgm_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_momentum_after_kgm_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_before_kgm2_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_after_kgm2_s = Eigen::Vector3d::Zero();
  // The self-aligning latch's correction of b: how far b's geometric centre was from its slot,
  // and the angle between b's attitude and a's.
  double correction_m = 0;
  double correction_deg = 0;
  // The ports the merge closes: those of the merged group whose two modules are one in a and one
  // in b (1, 2 or 3). Module ids are global; level, sub_a, sub_b and the vertices as
  // assembly_ports gives them; `group` is the global index of the port's group at its level
  // (module id / 4^level); `point` is relative to the merged body's frame G (lattice units of r_a).
  std::vector<assembly::Port> closed_ports;
};

// a stays put (the group being built), b arrives. Both are bodies of the same fractal with
// disjoint modules that the group's ports connect (std::invalid_argument otherwise). b's
// modules land exactly on their slots: all modules of the fractal share one attitude.
MergeResult merge_bodies(const scenario::Scenario& scenario, const BodyModel& a, const BodyState& state_a,
                         const BodyModel& b, const BodyState& state_b);

// Where the frame G of the group (level, first_module) sits relative to the frame G of the group
// (from_level, from_first_module), exactly, lattice units of r_a, zero attitude. Any two aligned
// groups of the fractal: nested, neighbours or far apart. A body's G is its group's.
assembly::LatticePoint group_offset_lattice(int from_level, int from_first_module, int level, int first_module);

// The state b would have if it sat in its slot next to a and moved rigidly with a: a's attitude
// and angular velocity, b's com where the lattice puts it, the velocity of that point of a.
BodyState slot_state(const scenario::Scenario& scenario, const BodyModel& a, const BodyState& state_a,
                     const BodyModel& b);

// Linear momentum m v and angular momentum about the world origin c x m v + R I R^T omega of a
// rigid body of mass properties `mass` (com, inertia about it, B axes) in state `s`.
Eigen::Vector3d linear_momentum_kgm_s(double mass_kg, const BodyState& s);
Eigen::Vector3d angular_momentum_kgm2_s(double mass_kg, const Eigen::Matrix3d& inertia_B_kgm2, const BodyState& s);

}  // namespace ftasim::engine
