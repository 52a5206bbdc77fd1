// The cascaded controller of the prototype: position loop -> attitude loop -> body-rate PID, with yaw.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/scenario.h"

namespace ftasim::engine {

// What the guidance asks of one body at one instant.
struct Setpoint {
  scenario::Guidance guidance = scenario::Guidance::Position;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  // of the body's geometric centre
  // The reference velocity of the geometric centre (a linear path's segment velocity; zero while
  // a waypoint holds). The controllers feed back the velocity error against it.
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  // The reference acceleration (a smooth path's; zero otherwise): the PID adds it to its
  // commanded acceleration, so the path is tracked without the a / kp lag. (The LQR does not:
  // its hover model would need the tilt that gives it.)
  Eigen::Vector3d acceleration_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Matrix3d attitude_WB = Eigen::Matrix3d::Identity();  // attitude guidance only
};

// The body as the controller sees it: geometric-centre position, attitude and velocities.
struct ControlState {
  Eigen::Vector3d position_W;
  Eigen::Vector3d velocity_W;  // of the centre of mass
  Eigen::Matrix3d R_WB;
  Eigen::Vector3d omega_B;
};

// The PID's integrators: what its updates carry from one to the next (the State's).
struct PidState {
  Eigen::Vector3d position_integral = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_integral = Eigen::Vector3d::Zero();
};
template <class V>
void visit_fields(V& v, PidState& s) {
  v(s.position_integral);
  v(s.rate_integral);
}

// Output: thrust along body z [N] and torques about the body axes at the com [N m]. The gains
// and the body's mass properties (the design, the Model's); the integrators are passed in.
class CascadedPid {
 public:
  CascadedPid(const scenario::PidSpec& gains, double mass_kg, const Eigen::Matrix3d& inertia_B, double dt_s);
  Eigen::Vector4d update(PidState& state, const ControlState& s, const Setpoint& sp) const;

 private:
  scenario::PidSpec g_;
  double mass_kg_;
  Eigen::Matrix3d inertia_B_;
  double dt_s_;
};

}  // namespace ftasim::engine
