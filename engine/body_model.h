// BodyModel: one rigid body of the simulation (a free module or an assembled group), compiled from the Spec.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/ids.h"
#include "assembly/mass_properties.h"
#include "assembly/module_spec.h"
#include "assembly/rotor_set.h"
#include "engine/scenario.h"

namespace ftasim::engine {

// Frames: G is the body's geometric frame (origin at the centroid of its own tetrahedron, axes
// the world's at zero attitude); B has the same axes with its origin at the body's centre of
// mass; P is B turned onto the principal axes (Bullet keeps inertia diagonal in its base frame).
struct BodyModel {
  // The body is (part of) one group of the fractal: a `level`-assembly of modules first_module ..
  // first_module + 4^level - 1, of which `modules` are present (all of them for a complete group),
  // in increasing id order. G is the GROUP's geometric centre even when some modules are absent,
  // so every module sits at its exact lattice position in the group.
  int level = 0;
  int first_module = 0;
  std::vector<assembly::ModuleId> modules;
  assembly::MassProperties mass_G;        // com relative to G's origin, inertia about the com, B axes
  Eigen::Matrix3d principal_axes_B;       // columns: P's axes in B (a proper rotation)
  Eigen::Vector3d principal_moments_kgm2; // inertia in P (diagonal)
  std::vector<Eigen::Vector3d> module_centres_B;  // each module's centroid relative to the com
  // Each module with the payloads fixed to it, com relative to the body's com, B axes: the links
  // of the multibody representation.
  std::vector<assembly::MassProperties> module_mass_B;
  // The latch graph (the group's ports between present modules) as a spanning tree in
  // breadth-first order from module index 0 (parents before children, as Bullet's multibody
  // wants): parent[i] is the index (into `modules`) of module i's parent, -1 for the root;
  // order[] lists module indices in that order.
  std::vector<int> tree_parent, tree_order;
  double module_circumradius_m = 0;       // of one module's tetrahedron (for its collider)
  std::vector<assembly::Rotor> rotors;    // the present modules' only: flat ids (4 m + k - 1), positions relative to G's origin
  double mass_kg() const { return mass_G.mass_kg; }
};

// The body of initial entry `body`: its modules (with latch hardware as the target assembly
// says), the payloads that sit on its modules, and its rotors. compile_group_body over the whole
// group.
BodyModel compile_body(const scenario::Scenario& scenario, const scenario::InitialBody& body);

// A body made of `modules` (global ids, strictly increasing, non-empty) of the group of level
// `group_level` that starts at `group_first_module` (a multiple of 4^group_level): a free module,
// a complete group, or a group being docked together. Mass properties are the present modules'
// with their payloads and latch hardware as the target assembly says; the latch tree runs over
// the group's ports between present modules. Throws std::invalid_argument for a bad group, a
// module outside it, unsorted or repeated ids, or modules not connected through ports.
BodyModel compile_group_body(const scenario::Scenario& scenario, int group_level, int group_first_module,
                             std::span<const assembly::ModuleId> modules);

// Rotation of attitude `rpy_deg` (roll, pitch, yaw; Z-Y-X): world from body.
Eigen::Matrix3d rotation_from_rpy_deg(const std::array<double, 3>& rpy_deg);

}  // namespace ftasim::engine
