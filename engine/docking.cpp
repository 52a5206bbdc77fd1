// Docking logic: neighbours in the target assembly, the slot error, the latch state machine, the coupling wrench and the pull constraint's slot.
#include "engine/docking.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <Eigen/Geometry>

#include "engine/rotation_vector.h"

namespace ftasim::engine {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kTimeTolerance_s = 1e-9;

// Frame G's origin of a body in the world.
Eigen::Vector3d g_origin_W(const BodyModel& model, const BodyState& state) {
  return state.com_W - state.q_WB * model.mass_G.com_m;
}

// Everything the measure and the wrench share: the arriving body's G, its slot point and the
// relative velocity of that G, all in the world frame.
struct SlotKinematics {
  Eigen::Vector3d g_W;      // arriving body's G
  Eigen::Vector3d slot_W;   // its slot point
  Eigen::Vector3d v_rel_W;  // velocity of g_W relative to the receiving body's velocity field there
};

SlotKinematics slot_kinematics(const DockingPair& pair, const BodyModel& arr, const BodyState& sa,
                               const BodyModel& rec, const BodyState& sr) {
  SlotKinematics k;
  k.g_W = g_origin_W(arr, sa);
  k.slot_W = g_origin_W(rec, sr) + sr.q_WB * pair.slot_offset_m;
  const Eigen::Vector3d v_g = sa.velocity_W + sa.omega_W.cross(k.g_W - sa.com_W);
  k.v_rel_W = v_g - (sr.velocity_W + sr.omega_W.cross(k.g_W - sr.com_W));
  return k;
}

// The rotation angle of a unit quaternion, in [0, pi].
double angle_of(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())); }

Eigen::Vector3d clamped(const Eigen::Vector3d& v, double bound) {
  const double n = v.norm();
  return n > bound ? Eigen::Vector3d(v * (bound / n)) : v;
}

}  // namespace

std::optional<DockingPair> docking_pair(const BodyModel& a, const BodyModel& b, int target_level) {
  assert(a.module_circumradius_m > 0 && a.module_circumradius_m == b.module_circumradius_m);
  return assembly::docking_pair({a.level, a.first_module, a.modules}, {b.level, b.first_module, b.modules}, target_level,
                                a.module_circumradius_m);
}

DockingMeasure measure(const DockingPair& pair, const BodyModel& a, const BodyState& state_a, const BodyModel& b,
                       const BodyState& state_b) {
  const BodyModel* models[2] = {&a, &b};
  const BodyState* states[2] = {&state_a, &state_b};
  const BodyState& sa = *states[pair.arriving];
  const BodyState& sr = *states[pair.receiving];
  const SlotKinematics k = slot_kinematics(pair, *models[pair.arriving], sa, *models[pair.receiving], sr);
  // In the receiving body's frame, d/dt of the error is R^T v_rel (the frame's own turning
  // cancels against the slot's motion), so the closing speed is exactly -axis . R^T v_rel.
  const Eigen::Matrix3d R_WR = sr.q_WB.toRotationMatrix();
  DockingMeasure m;
  m.error_R = R_WR.transpose() * (k.g_W - k.slot_W);
  m.axial_gap_m = m.error_R.dot(pair.axis);
  m.lateral_m = (m.error_R - m.axial_gap_m * pair.axis).norm();
  m.attitude_deg = kDeg * angle_of(sr.q_WB.conjugate() * sa.q_WB);
  m.closing_speed_m_s = -(R_WR.transpose() * k.v_rel_W).dot(pair.axis);
  m.relative_speed_m_s = k.v_rel_W.norm();
  m.relative_rate_deg_s = kDeg * (sa.omega_W - sr.omega_W).norm();
  return m;
}

bool in_capture_envelope(const DockingMeasure& m, const scenario::DockingSpec& spec) {
  return std::abs(m.axial_gap_m) <= spec.capture_gap_m && m.lateral_m <= spec.capture_lateral_m &&
         m.attitude_deg <= spec.capture_attitude_deg && std::abs(m.closing_speed_m_s) <= spec.capture_closing_speed_m_s &&
         m.relative_rate_deg_s <= spec.capture_rate_deg_s;
}

bool in_latch_gate(const DockingMeasure& m, const scenario::DockingSpec& spec) {
  return std::abs(m.axial_gap_m) <= spec.latch_gap_m && m.lateral_m <= spec.latch_gap_m &&
         m.attitude_deg <= spec.latch_attitude_deg && m.relative_speed_m_s <= spec.latch_speed_m_s;
}

LatchStep LatchPair::release(std::string_view reason) {
  state_ = LatchState::Free;
  backing_off_ = true;
  hold_start_s_.reset();
  ++failed_captures_;
  last_release_reason_ = reason;
  return {LatchEvent::Released, reason};
}

LatchStep LatchPair::update(const DockingMeasure& m, double t_s, const scenario::DockingSpec& spec) {
  switch (state_) {
    case LatchState::Latched:
      return {};
    case LatchState::Free:
      if (backing_off_) {
        if (m.axial_gap_m < spec.standoff_m) return {};
        backing_off_ = false;
        return {LatchEvent::BackedOff, {}};
      }
      if (!in_capture_envelope(m, spec)) return {};
      state_ = LatchState::Captured;
      capture_time_s_ = t_s;
      ++captures_;
      if (in_latch_gate(m, spec)) hold_start_s_ = t_s;
      return {LatchEvent::Captured, {}};
    case LatchState::Captured:
      break;
  }
  if (in_latch_gate(m, spec)) {
    if (!hold_start_s_) hold_start_s_ = t_s;
    if (t_s - *hold_start_s_ >= spec.latch_hold_s - kTimeTolerance_s) {
      state_ = LatchState::Latched;
      latch_time_s_ = t_s;
      return {LatchEvent::Latched, {}};
    }
  } else {
    hold_start_s_.reset();  // the hold counts continuous time in the gate only
  }
  if (std::abs(m.axial_gap_m) > spec.release_gap_m) return release("gap_opened");
  if (t_s - *capture_time_s_ >= spec.capture_timeout_s - kTimeTolerance_s) return release("timeout");
  return {};
}

CouplingWrench coupling_wrench(const DockingPair& pair, const BodyModel& a, const BodyState& state_a,
                               const BodyModel& b, const BodyState& state_b, const scenario::DockingSpec& spec) {
  const BodyModel* models[2] = {&a, &b};
  const BodyState* states[2] = {&state_a, &state_b};
  const BodyModel& arr = *models[pair.arriving];
  const BodyModel& rec = *models[pair.receiving];
  const BodyState& sa = *states[pair.arriving];
  const BodyState& sr = *states[pair.receiving];
  const SlotKinematics k = slot_kinematics(pair, arr, sa, rec, sr);
  const double w = spec.pull_frequency_rad_s, z = spec.pull_damping_ratio;
  // The pair's reduced mass and inertia: the spring-damper then sets the relative motion's
  // natural frequency and damping ratio whatever the two bodies weigh.
  const double mu = arr.mass_kg() * rec.mass_kg() / (arr.mass_kg() + rec.mass_kg());
  const Eigen::Matrix3d Ra = sa.q_WB.toRotationMatrix(), Rr = sr.q_WB.toRotationMatrix();
  const Eigen::Matrix3d Ia = Ra * arr.mass_G.inertia_kgm2 * Ra.transpose();
  const Eigen::Matrix3d Ir = Rr * rec.mass_G.inertia_kgm2 * Rr.transpose();
  const Eigen::Matrix3d J = (Ia.inverse() + Ir.inverse()).inverse();
  const Eigen::Vector3d force =
      clamped(-mu * (w * w * (k.g_W - k.slot_W) + 2.0 * z * w * k.v_rel_W), spec.pull_force_N);
  // The slot attitude is the receiving body's; theta turns it onto the arriving body's (world).
  // Normalised first, as this wrench always did (outputs depend on the last bits).
  const Eigen::Vector3d theta = rotation_vector((sa.q_WB * sr.q_WB.conjugate()).normalized());
  const Eigen::Vector3d torque =
      clamped(-J * (w * w * theta + 2.0 * z * w * (sa.omega_W - sr.omega_W)), spec.pull_torque_Nm);
  CouplingWrench out;
  const std::size_t ia = static_cast<std::size_t>(pair.arriving), ir = static_cast<std::size_t>(pair.receiving);
  out.force_W[ia] = force;
  out.torque_W[ia] = torque;
  out.force_W[ir] = -force;
  out.torque_W[ir] = -torque + (sa.com_W - sr.com_W).cross(-force);
  return out;
}

SlotPullDef slot_pull_def(const DockingPair& pair, const BodyModel& a, const BodyModel& b,
                          const scenario::DockingSpec& spec) {
  const BodyModel& arr = pair.arriving == 0 ? a : b;
  const BodyModel& rec = pair.arriving == 0 ? b : a;
  SlotPullDef def;
  // In the slot the two frames B coincide in attitude and the arriving G sits at slot_offset_m
  // from the receiving G; each com is at mass_G.com_m from its own G.
  def.slot_com_B = pair.slot_offset_m + arr.mass_G.com_m - rec.mass_G.com_m;
  def.law.force_N = spec.pull_force_N;
  def.law.torque_Nm = spec.pull_torque_Nm;
  def.law.frequency_rad_s = spec.pull_frequency_rad_s;
  def.law.damping_ratio = spec.pull_damping_ratio;
  return def;
}

}  // namespace ftasim::engine
