// PhysicsWorld: the Bullet multibody world of one simulation (double precision), behind a Bullet-free interface.
#pragma once

#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/body_model.h"

namespace ftasim::engine {

// Pose and velocity of a body: com position, attitude of frame B (world from B), velocities in
// the world frame.
struct BodyState {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();
};

// What Bullet itself holds for a body, read back from its own objects (for cross-checks).
struct BulletMassReadback {
  double mass_kg = 0;
  Eigen::Vector3d inertia_diag_kgm2 = Eigen::Vector3d::Zero();  // in Bullet's base frame P
  Eigen::Matrix3d inertia_W_kgm2 = Eigen::Matrix3d::Zero();     // the same, turned into world axes
  int collider_children = 0;
};

struct GroundDef {
  double half_extent_m = 500.0;  // a large finite box: an infinite plane pairs with every collider (PITFALLS.md)
  double friction = 0.8;
};

class PhysicsWorld {
 public:
  PhysicsWorld(double dt_s, const GroundDef& ground = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // A rigid body (collapsed representation): one base with the body's mass and principal
  // inertia and a compound collider of its modules' tetrahedra. Returns its index.
  int add_body(const BodyModel& body, const BodyState& initial);

  BodyState state(int body) const;
  // World-frame force at the com and torque; cleared by each step().
  void apply(int body, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  // One Bullet step of dt: gravity, applied forces, contacts.
  void step();
  BulletMassReadback readback(int body) const;
  // Whether any body touches the ground (a contact with penetration or touch).
  bool touches_ground(int body) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ftasim::engine
