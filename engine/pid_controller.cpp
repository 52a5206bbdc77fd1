// The cascaded controller: geometric attitude error on SO(3), gains scaled by the body's mass and inertia.
#include "engine/pid_controller.h"
#include "assembly/gravity.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace ftasim::engine {

namespace {
constexpr double kGravity = assembly::kGravity_m_s2;
Eigen::Vector3d vee(const Eigen::Matrix3d& m) { return Eigen::Vector3d(m(2, 1), m(0, 2), m(1, 0)); }
}  // namespace

CascadedPid::CascadedPid(const scenario::PidSpec& gains, double mass_kg, const Eigen::Matrix3d& inertia_B, double dt_s)
    : g_(gains), mass_kg_(mass_kg), inertia_B_(inertia_B), dt_s_(dt_s) {}

Eigen::Vector4d CascadedPid::update(PidState& state, const ControlState& s, const Setpoint& sp) const {
  // Position loop: commanded acceleration, then the thrust vector that gives it against gravity.
  const Eigen::Vector3d error = sp.position_W - s.position_W;
  // The integral only trims the last centimetres: it runs within kIntegralBand_m of the setpoint
  // (a long approach would otherwise wind it up into an overshoot) and is bounded to what
  // 2 m/s^2 of acceleration can undo.
  constexpr double kIntegralBand_m = 0.05;
  const double integral_limit = g_.position_ki_per_s3 > 0 ? 2.0 / g_.position_ki_per_s3 : 0.0;
  for (int i = 0; i < 3; ++i)
    if (std::abs(error[i]) < kIntegralBand_m)
      state.position_integral[i] = std::clamp(state.position_integral[i] + error[i] * dt_s_, -integral_limit, integral_limit);
  // The damping acts on the velocity error (v_ref - v), so that a moving reference is tracked
  // without the kd v / kp lag. Written as -(v - v_ref): with v_ref = 0 that is bit for bit the
  // -v of a held waypoint (v - 0 is v exactly, signed zeros included).
  Eigen::Vector3d accel = g_.position_kp_per_s2 * error - g_.position_kd_per_s * (s.velocity_W - sp.velocity_W) +
                          g_.position_ki_per_s3 * state.position_integral;
  if (!sp.acceleration_W.isZero()) accel += sp.acceleration_W;  // not `+ 0`: it would turn -0 into +0
  Eigen::Vector3d thrust_W = mass_kg_ * (accel + Eigen::Vector3d(0, 0, kGravity));
  thrust_W.z() = std::max(thrust_W.z(), 0.1 * mass_kg_ * kGravity);  // never command a dive thrust-down
  // Tilt limit: shorten the horizontal part so that the thrust direction stays in the cone.
  const double max_tan = std::tan(g_.max_tilt_deg * std::numbers::pi / 180.0);
  const double horizontal = thrust_W.head<2>().norm();
  if (horizontal > max_tan * thrust_W.z()) thrust_W.head<2>() *= max_tan * thrust_W.z() / horizontal;

  Eigen::Matrix3d R_des;
  if (sp.guidance == scenario::Guidance::Attitude) {
    R_des = sp.attitude_WB;
    // Hold altitude: the vertical thrust component supplies the z loop's demand.
    const double cos_tilt = std::max(R_des(2, 2), 0.2);
    thrust_W = R_des.col(2) * (thrust_W.z() / cos_tilt);
  } else {
    const Eigen::Vector3d b3 = thrust_W.normalized();
    const Eigen::Vector3d heading(std::cos(sp.yaw_rad), std::sin(sp.yaw_rad), 0.0);
    const Eigen::Vector3d b2 = b3.cross(heading).normalized();
    R_des.col(0) = b2.cross(b3);
    R_des.col(1) = b2;
    R_des.col(2) = b3;
  }
  const double thrust_N = thrust_W.dot(s.R_WB.col(2));

  // Attitude loop: the geometric error e_R = vee(R_d^T R - R^T R_d) / 2 gives body-rate commands.
  const Eigen::Vector3d e_R = 0.5 * vee(R_des.transpose() * s.R_WB - s.R_WB.transpose() * R_des);
  Eigen::Vector3d rate_cmd(-g_.attitude_kp_per_s * e_R.x(), -g_.attitude_kp_per_s * e_R.y(), -g_.yaw_kp_per_s * e_R.z());
  rate_cmd = rate_cmd.cwiseMax(-g_.max_rate_rad_s).cwiseMin(g_.max_rate_rad_s);

  // Rate loop: angular acceleration command through the body's inertia, plus the gyroscopic term.
  const Eigen::Vector3d rate_error = rate_cmd - s.omega_B;
  const double rate_limit = g_.rate_ki_per_s2 > 0 ? 5.0 / g_.rate_ki_per_s2 : 0.0;
  state.rate_integral = (state.rate_integral + rate_error * dt_s_).cwiseMax(-rate_limit).cwiseMin(rate_limit);
  const Eigen::Vector3d alpha = g_.rate_kp_per_s * rate_error + g_.rate_ki_per_s2 * state.rate_integral;
  const Eigen::Vector3d torque = inertia_B_ * alpha + s.omega_B.cross(inertia_B_ * s.omega_B);
  return Eigen::Vector4d(std::max(thrust_N, 0.0), torque.x(), torque.y(), torque.z());
}

}  // namespace ftasim::engine
