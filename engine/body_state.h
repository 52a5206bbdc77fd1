// BodyState and Wrench: a rigid body's pose, velocities and loads as plain Eigen values, with no physics engine behind them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ftasim::engine {

// Kept apart from the Bullet adapter (engine/bullet/physics_world.h) so that the docking law, the
// merge, the per-body control steps and the MuJoCo baseline can read and write states without
// depending on the integrator that produces them.

// Pose and velocity of a body: com position, attitude of frame B (world from B), velocities in
// the world frame.
struct BodyState {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();
};

// Force and torque on a body in its own frame B (the assembly frame: origin at the body's
// centre of mass, axes the world's at zero attitude).
struct Wrench {
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();
};

}  // namespace ftasim::engine
