// The MuJoCo 2.2.2 baseline of a flight benchmark scene: the same bodies as MJCF, flown by ftasim's own rotors, drag and controller.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/body_model.h"
#include "engine/body_state.h"
#include "engine/rotor_bank.h"
#include "engine/scenario.h"
#include "tools/bench/hover_bench.h"

namespace ftasim::bench {

// The ground at z = 0. A plane is MuJoCo's own ground and its faster one (a sphere-plane test
// per module); a box is ftasim's shape (1000 m square, 1 m thick): its bounding sphere holds
// every geom, so MuJoCo runs a sphere-box test per module per step (at level 5 about twice
// the collision time of the plane).
enum class MujocoGround { Plane, Box };

// The scene as MJCF: per initial body one free body whose frame is the engine's frame B (origin
// at the body's centre of mass, the world's axes at zero attitude), with the body's mass and full
// inertia (`<inertial pos="0 0 0" fullinertia=...>`) and one sphere geom per module (centred on
// the module's centroid, radius the module's circumradius: it bounds the tetrahedron that
// ftasim collides with); and the ground. Semi-implicit Euler at the scene's physics step (the
// integrator Bullet uses too), gravity 9.80665, no damping.
std::string mujoco_xml(const scenario::Scenario& scene, const std::vector<engine::BodyModel>& bodies,
                       MujocoGround ground = MujocoGround::Plane);

// What MuJoCo compiled for one body: mass, centre of mass and inertia about it, frame B.
struct MujocoMass {
  double mass_kg = 0;
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_B_kgm2 = Eigen::Matrix3d::Zero();
};

// Accelerations of a body's centre of mass from MuJoCo's forward dynamics, world frame.
struct BodyAcceleration {
  Eigen::Vector3d linear_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_W = Eigen::Vector3d::Zero();
};

// One scene in MuJoCo under the engine's closed loop (the scenario's controller; no open-loop
// tables), with the engine's own per-body steps (engine/body_runtime.h: guide and control at the
// control rate, motor lag, rotor and drag wrench), except that the wrench goes into the free joint's qfrc_applied (translation world frame, rotation body frame,
// at the com: MuJoCo's fast path, PITFALLS.md) and mj_step integrates.
class MujocoScene {
 public:
  explicit MujocoScene(const scenario::Scenario& scene, MujocoGround ground = MujocoGround::Plane);
  ~MujocoScene();
  MujocoScene(const MujocoScene&) = delete;
  MujocoScene& operator=(const MujocoScene&) = delete;

  void step();
  bool finished() const;
  std::int64_t steps() const;
  double time_s() const;

  int body_count() const;
  const engine::BodyModel& body_model(int b) const;
  engine::BodyState body_state(int b) const;
  // The body's geometric centre, as engine::Simulation::body_position_W.
  Eigen::Vector3d body_position_W(int b) const;
  double position_error_m() const;
  // "ok", "diverged", "crashed" or "lost_control", as the engine's monitor decides them.
  const std::string& status() const;
  const engine::RotorBank& rotors() const;
  const engine::RotorState& rotor_state() const;
  const std::string& xml() const;
  int geom_count() const;

  MujocoMass mass(int b) const;
  // Forward dynamics at the current state with only this wrench applied (to body b, at its com),
  // written through the same qfrc_applied path that step() uses; gravity included. Leaves the
  // state as it was.
  BodyAcceleration acceleration_under(int b, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  // Wall time spent inside mj_step so far.
  double physics_s() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Flies the scene in MuJoCo for its whole duration. Wall time covers the stepping only; build_s
// is writing the MJCF, compiling it and setting up the controllers. `physics_s`, when given,
// gets the part of wall_s spent inside mj_step.
FlightTiming time_mujoco(const scenario::Scenario& scene, MujocoGround ground = MujocoGround::Plane,
                         double* physics_s = nullptr);

}  // namespace ftasim::bench
