// Where a scenario's bodies start: whether their colliders go into the ground or into each other.
#pragma once

#include <array>
#include <vector>

#include "assembly/module_spec.h"
#include "engine/scenario.h"

namespace ftasim::engine {

// Bodies may start touching the ground or each other (two bodies in their slots share a port
// vertex), but not go into it by more than this.
inline constexpr double kInitialOverlapTolerance_m = 0.001;

inline constexpr int kGround = -1;

inline constexpr int kObstacle = -2;

// One body that starts inside the ground, an obstacle or another body.
struct InitialOverlap {
  int body = 0;         // index into Scenario::initial
  int other = kGround;  // an earlier body's index, kGround or kObstacle
  int obstacle = -1;    // kObstacle: index into Scenario::obstacles
  // How far the solid tetrahedra go into the ground (below z = 0) or into each other; for an
  // obstacle, how far the collider (the solid grown by Bullet's margin) goes into it.
  double depth_m = 0;
  double lowest_z_m = 0;  // the ground: the body's lowest point
};

// The colliders of the scenario's initial bodies at their initial poses, as PhysicsWorld builds
// them (one tetrahedron per module, in the scenario's representation), checked against the
// ground, the obstacles and each other: every overlap deeper than tolerance_m (with an obstacle,
// any touch of the collider: a flying body strikes what it touches), for each body in order its
// ground overlap first, then its obstacles' and then those with earlier bodies.
//
// The ground is the half-space below z = 0: PhysicsWorld's ground is a slab 1 m thick whose top
// is z = 0, and a body wholly below the slab would not touch it at all, yet it starts under the
// ground; a body's depth is its lowest vertex's. Between bodies Bullet's own narrow phase
// decides (PhysicsWorld::body_penetrations, one pass of collision detection without a step).
std::vector<InitialOverlap> initial_overlaps(const scenario::Scenario& scenario,
                                             double tolerance_m = kInitialOverlapTolerance_m);

// The lowest point of a body's colliders (its modules' tetrahedra) below its geometric centre at
// attitude rpy_deg: negative, the depth of the body under its centre. From the fractal's
// geometry (assembly/), without compiling the body.
double lowest_point_below_centre_m(const assembly::ModuleSpec& module, int level, const std::array<double, 3>& rpy_deg);

// The height of a body's geometric centre when it rests on the ground at attitude rpy_deg: its
// lowest collider (the tetrahedron grown by Bullet's margin) just touching z = 0.
double resting_centre_height_m(const assembly::ModuleSpec& module, int level, const std::array<double, 3>& rpy_deg);

}  // namespace ftasim::engine
