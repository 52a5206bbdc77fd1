// Tests of engine/lqr_controller: the Riccati solver, the wrench/rotor-input equivalence, the error state and a faulted nonlinear flight.
#include "engine/lqr_controller.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "assembly/allocation.h"
#include "engine/body_model.h"
#include "engine/drag.h"
#include "engine/linearize.h"
#include "engine/bullet/physics_world.h"
#include "engine/rotor_bank.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;
constexpr double kDeg = std::numbers::pi / 180.0;

double care_residual_rel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                         const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd res = A.transpose() * P + P * A - P * B * R.llt().solve(B.transpose()) * P + Q;
  return res.norm() / Q.norm();
}

TEST(SolveCare, ClosedFormsOfSmallSystems) {
  // Scalar: 2 a p - p^2 b^2 / r + q = 0 with a = b = q = r = 1: p = 1 + sqrt(2).
  const Eigen::MatrixXd one = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_NEAR(solve_care(one, one, one, one)(0, 0), 1.0 + std::sqrt(2.0), 1e-13);
  // Double integrator, Q = 1, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]].
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const Eigen::MatrixXd P = solve_care(A, B, Eigen::MatrixXd::Identity(2, 2), one);
  Eigen::MatrixXd expected(2, 2);
  expected << std::sqrt(3.0), 1.0, 1.0, std::sqrt(3.0);
  EXPECT_LT((P - expected).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(SolveCare, RejectsAnUnstabilisablePair) {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_THROW(solve_care(one, Eigen::MatrixXd::Zero(1, 1), one, one), std::invalid_argument);
}

// The torque authority of an assembly's rotors between their default speed bounds.
Eigen::Vector3d hover_authority_Nm(const assembly::ModuleSpec& module, const assembly::Rotorcraft& craft) {
  const auto& rs = module.rotor;
  const assembly::Effectiveness E =
      assembly::effectiveness_matrix(craft.rotors, craft.mass.com_m, rs.k_thrust_N_per_rad2s2, rs.k_drag_Nm_per_rad2s2);
  const std::vector<double> lower(craft.rotors.size(), rs.speed_min_rad_s * rs.speed_min_rad_s);
  const std::vector<double> upper(craft.rotors.size(), rs.speed_max_rad_s * rs.speed_max_rad_s);
  return torque_authority_Nm(E, craft.mass.mass_kg * kG, lower, upper);
}

TEST(LqrDesign, HoverRiccatiSolvedAtEveryLevel) {
  const assembly::ModuleSpec module;
  for (int level = 0; level <= 5; ++level) {
    const assembly::Rotorcraft craft = assembly::assembly_rotorcraft(module, level);
    const Eigen::Vector3d authority = hover_authority_Nm(module, craft);
    const LqrDesign d = design_hover_lqr(LqrWeights{}, craft.mass.mass_kg, craft.mass.inertia_kgm2, authority);
    // Riccati residual in physical units, relative to |Q|.
    EXPECT_LT(care_residual_rel(d.A, d.B, d.Q, d.R, d.P), 1e-9) << level;
    EXPECT_LT((d.P - d.P.transpose()).cwiseAbs().maxCoeff(), 1e-14 * d.P.cwiseAbs().maxCoeff()) << level;
    const Eigen::SelfAdjointEigenSolver<assembly::StateMatrix> eig(d.P);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << level;
    // K = R^-1 B^T P, and A - B K is Hurwitz.
    EXPECT_LT((d.K - d.R.inverse() * d.B.transpose() * d.P).cwiseAbs().maxCoeff(), 1e-12 * d.K.cwiseAbs().maxCoeff());
    const Eigen::VectorXcd poles = (d.A - d.B * d.K).eigenvalues();
    EXPECT_LT(poles.real().maxCoeff(), 0.0) << level;
  }
}

// Weights within a factor of ten of the defaults either way (every corner of that box), at the
// smallest and the largest level, design a stabilising gain. (Much wider spreads fail for want
// of precision, and the scenario loader reports them: tools/scenario.)
TEST(LqrDesign, EveryCornerOfATenfoldBoxAroundTheDefaultsDesigns) {
  const assembly::ModuleSpec module;
  for (int level : {0, 5}) {
    const assembly::Rotorcraft craft = assembly::assembly_rotorcraft(module, level);
    const Eigen::Vector3d authority = hover_authority_Nm(module, craft);
    for (int corner = 0; corner < 128; ++corner) {
      const LqrWeights d0;
      const auto size = [&](int bit, double nominal) { return (corner >> bit & 1) ? 10.0 * nominal : 0.1 * nominal; };
      LqrWeights w;
      w.position_m = size(0, d0.position_m);
      w.velocity_m_s = size(1, d0.velocity_m_s);
      w.tilt_deg = size(2, d0.tilt_deg);
      w.yaw_deg = size(3, d0.yaw_deg);
      w.rate_deg_s = size(4, d0.rate_deg_s);
      w.thrust_fraction = size(5, d0.thrust_fraction);
      w.torque_fraction = size(6, d0.torque_fraction);
      LqrDesign d;
      ASSERT_NO_THROW(d = design_hover_lqr(w, craft.mass.mass_kg, craft.mass.inertia_kgm2, authority))
          << "level " << level << " corner " << corner;
      const Eigen::VectorXcd poles = (d.A - d.B * d.K).eigenvalues();
      EXPECT_LT(poles.real().maxCoeff(), 0.0) << "level " << level << " corner " << corner;
    }
  }
}

TEST(LqrDesign, WrenchInputLqrIsTheRotorInputLqrWhenTheAllocationIsExact) {
  // The claim in lqr_controller.h, checked on the 16-rotor 1-assembly: the rotor-input LQR with
  // weights R_r has the same P as the wrench-input one with R_w = (E R_r^-1 E^T)^-1, and its gain
  // is the weighted minimum-norm allocation of the wrench gain.
  const assembly::Rotorcraft craft = assembly::assembly_rotorcraft(assembly::ModuleSpec{}, 1);
  const assembly::HoverLinearization lin = assembly::linearize_hover(craft);
  const Eigen::MatrixXd E = assembly::hover_wrench_jacobian(craft, lin.hover.speed_rad_s).bottomRows<4>();
  const Eigen::Index n = E.cols();
  Eigen::VectorXd dw_ok = 0.1 * lin.hover.speed_rad_s;  // Bryson: 10 % of each rotor's speed
  const Eigen::MatrixXd R_r = dw_ok.array().square().inverse().matrix().asDiagonal();
  const Eigen::MatrixXd R_r_inv = dw_ok.array().square().matrix().asDiagonal();
  const Eigen::MatrixXd R_w = (E * R_r_inv * E.transpose()).inverse();
  const Eigen::MatrixXd Q = design_hover_lqr(LqrWeights{}, 1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones()).Q;
  const Eigen::MatrixXd B_w = assembly::hover_wrench_input_matrix(craft.mass.mass_kg, craft.mass.inertia_kgm2);
  const Eigen::MatrixXd A = lin.A;
  const Eigen::MatrixXd P_r = solve_care(A, lin.B, Q, R_r);
  const Eigen::MatrixXd P_w = solve_care(A, B_w, Q, R_w);
  EXPECT_LT(care_residual_rel(A, lin.B, Q, R_r, P_r), 1e-9);
  EXPECT_LT((P_r - P_w).cwiseAbs().maxCoeff(), 1e-9 * P_w.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd K_r = R_r.llt().solve(Eigen::MatrixXd(lin.B.transpose() * P_r));
  const Eigen::MatrixXd K_w = R_w.llt().solve(B_w.transpose() * P_w);
  EXPECT_LT((E * K_r - K_w).cwiseAbs().maxCoeff(), 1e-9 * K_w.cwiseAbs().maxCoeff());
  EXPECT_LT((K_r - R_r_inv * E.transpose() * R_w * K_w).cwiseAbs().maxCoeff(), 1e-9 * K_r.cwiseAbs().maxCoeff());
  EXPECT_EQ(K_r.cols(), 12);
  EXPECT_EQ(K_r.rows(), n);
}

class LqrErrorState : public ::testing::Test {
 protected:
  LqrErrorState() : lqr_(LqrWeights{}, 0.74, Eigen::Vector3d(0.01, 0.012, 0.014).asDiagonal(), com_, Eigen::Vector3d(0.3, 0.3, 0.2)) {}
  ControlState at(const Eigen::Vector3d& position, double yaw_rad) const {
    ControlState s;
    s.R_WB = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.position_W = position;
    s.velocity_W.setZero();
    s.omega_B.setZero();
    return s;
  }
  Eigen::Vector3d com_{0.0, 0.0, -0.0026};
  LqrController lqr_;
};

TEST_F(LqrErrorState, AtTheSetpointItCommandsTheHoverWrench) {
  Setpoint sp;
  sp.position_W = Eigen::Vector3d(1, 2, 3);
  sp.yaw_rad = 0.7;
  EXPECT_LT(lqr_.error_state(at(sp.position_W, 0.7), sp).norm(), 1e-15);
  const Eigen::Vector4d u = lqr_.update(at(sp.position_W, 0.7), sp);
  EXPECT_NEAR(u(0), 0.74 * kG, 1e-12);
  EXPECT_LT(u.tail<3>().norm(), 1e-12);
}

TEST_F(LqrErrorState, ErrorsAreInTheHeadingFrameAndYawWraps) {
  Setpoint sp;
  sp.yaw_rad = 179.0 * kDeg;
  // Heading 179 deg: the heading frame's x axis points (almost) along world -x.
  const assembly::StateVector e = lqr_.error_state(at(Eigen::Vector3d(-1.0, 0.0, 0.0), -179.0 * kDeg), sp);
  EXPECT_NEAR(e(assembly::kYaw), 2.0 * kDeg, 1e-12);  // -179 - 179 = -358 = +2 deg
  // The com sits on the rotation axis here, so the position error is the displacement turned.
  EXPECT_NEAR(e(assembly::kPosX), std::cos(179.0 * kDeg) * -1.0, 1e-12);
  EXPECT_NEAR(e(assembly::kPosY), -std::sin(179.0 * kDeg) * -1.0, 1e-12);
}

TEST_F(LqrErrorState, AttitudeGuidanceHoldsTheCommandedAttitude) {
  // At the commanded attitude and altitude, away from the setpoint's x and y (which attitude
  // guidance leaves free), nothing is fed back but the hover thrust tilted to hold altitude.
  Setpoint sp;
  sp.guidance = scenario::Guidance::Attitude;
  sp.position_W = Eigen::Vector3d(0, 0, 2);
  sp.attitude_WB = rotation_from_rpy_deg({10.0, -5.0, 30.0});
  ControlState s = at(Eigen::Vector3d(0.5, -0.4, 2.0), 0.0);
  s.R_WB = sp.attitude_WB;
  s.position_W.z() = 2.0 + (sp.attitude_WB * com_ - s.R_WB * com_).z();
  EXPECT_LT(lqr_.error_state(s, sp).norm(), 1e-12);
  const Eigen::Vector4d u = lqr_.update(s, sp);
  EXPECT_NEAR(u(0), 0.74 * kG / sp.attitude_WB(2, 2), 1e-9);
  EXPECT_LT(u.tail<3>().norm(), 1e-9);
}

// A nonlinear closed loop with the engine's pieces, as Simulation's stages run them (Bullet
// world, rotor bank with motor lag and bounds, drag, allocator with preferred = current speeds),
// but with the LQR in place of the PID: Simulation itself is not changed here. The allocator's
// yaw target gets the rotors' friction torque sum_j s_j k_F w_j, which the effectiveness matrix
// leaves out (allocation.h).
struct Flight {
  double position_error_m = 0;
  double yaw_error_deg = 0;
  double max_tilt_deg = 0;
  double rate_rad_s = 0;
  bool saturated = false;  // at the end
};

Flight fly(int level, int failed_rotor, const Eigen::Vector3d& offset_m, double yaw_deg, double seconds) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody init;
  init.level = level;
  const BodyModel body = compile_body(s, init);
  const auto& rs = s.module.rotor;
  const double dt = 1e-3;
  const int control_every = 2;  // 500 Hz control at 1 kHz physics, the scenario defaults
  PhysicsWorld world(dt);
  const Eigen::Vector3d target(0.0, 0.0, 5.0);
  BodyState start;
  start.com_W = target + offset_m + body.mass_G.com_m;
  const int wi = world.add_body(body, start);
  RotorBank bank;
  bank.add_body(body.rotors, body.mass_G.com_m, rs);
  RotorState rotors = bank.initial_state();
  if (failed_rotor >= 0) bank.set_failed(rotors, static_cast<std::size_t>(failed_rotor), true);
  const std::size_t n = bank.size();
  std::vector<double> lower(n), upper(n), preferred(n, 0.0), f(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    lower[j] = rotors.lower_rad_s[j] * rotors.lower_rad_s[j];
    upper[j] = rotors.upper_rad_s[j] * rotors.upper_rad_s[j];
  }
  const assembly::Effectiveness E =
      assembly::effectiveness_matrix(body.rotors, body.mass_G.com_m, rs.k_thrust_N_per_rad2s2, rs.k_drag_Nm_per_rad2s2);
  assembly::Allocator allocator(E);
  const double weight = body.mass_kg() * kG;
  const LqrController lqr(LqrWeights{}, body.mass_kg(), body.mass_G.inertia_kgm2, body.mass_G.com_m,
                          torque_authority_Nm(E, weight, lower, upper));
  Setpoint sp;
  sp.position_W = target;
  sp.yaw_rad = yaw_deg * kDeg;

  allocator.allocate(Eigen::Vector4d(weight, 0, 0, 0), lower, upper, preferred, f);
  for (std::size_t j = 0; j < n; ++j) rotors.set_command(j, std::sqrt(std::max(f[j], 0.0)));
  rotors.hold_commands();
  Flight out;
  const auto steps = static_cast<long>(std::llround(seconds / dt));
  for (long i = 0; i < steps; ++i) {
    const BodyState st = world.state(wi);
    const Eigen::Matrix3d R = st.q_WB.toRotationMatrix();
    const Eigen::Vector3d omega_B = R.transpose() * st.omega_W;
    if (i % control_every == 0) {
      ControlState cs;
      cs.R_WB = R;
      cs.position_W = st.com_W - R * body.mass_G.com_m;
      cs.velocity_W = st.velocity_W;
      cs.omega_B = omega_B;
      Eigen::Vector4d u = lqr.update(cs, sp);
      for (std::size_t j = 0; j < n; ++j) u(3) += body.rotors[j].spin * rs.k_friction_Nm_s_per_rad * rotors.speed_rad_s[j];
      for (std::size_t j = 0; j < n; ++j) preferred[j] = rotors.speed_rad_s[j] * rotors.speed_rad_s[j];
      out.saturated = allocator.allocate(u, lower, upper, preferred, f).saturated;
      for (std::size_t j = 0; j < n; ++j) rotors.set_command(j, std::sqrt(std::max(f[j], 0.0)));
    }
    bank.update_motors(rotors, dt);
    const Wrench rotor = bank.body_wrench(rotors, 0, n, omega_B);
    const Wrench drag = body_drag(body.module_centres_B, s.module.drag, R.transpose() * st.velocity_W, omega_B);
    world.apply(wi, R * (rotor.force_B + drag.force_B), R * (rotor.torque_B + drag.torque_B));
    world.step();
    out.max_tilt_deg = std::max(out.max_tilt_deg, std::acos(std::clamp(R(2, 2), -1.0, 1.0)) / kDeg);
  }
  const BodyState st = world.state(wi);
  const Eigen::Matrix3d R = st.q_WB.toRotationMatrix();
  out.position_error_m = (st.com_W - R * body.mass_G.com_m - target).norm();
  out.yaw_error_deg = std::remainder(std::atan2(R(1, 0), R(0, 0)) - sp.yaw_rad, 2 * std::numbers::pi) / kDeg;
  out.rate_rad_s = st.omega_W.norm();
  return out;
}

TEST(LqrFlight, OneAssemblyWithAFailedRotorIsStabilised) {
  // Rotor 1 of module 0 stopped and bounded to [0, 0]: the allocator still finds a hover.
  const int failed = 0;
  {
    const assembly::Rotorcraft craft = assembly::assembly_rotorcraft(assembly::ModuleSpec{}, 1);
    const auto& rs = craft.rotor;
    std::vector<double> lower(16, rs.speed_min_rad_s * rs.speed_min_rad_s), upper(16, rs.speed_max_rad_s * rs.speed_max_rad_s);
    lower[failed] = upper[failed] = 0.0;
    ASSERT_TRUE(assembly::can_hover(
        assembly::effectiveness_matrix(craft.rotors, craft.mass.com_m, rs.k_thrust_N_per_rad2s2, rs.k_drag_Nm_per_rad2s2),
        craft.mass.mass_kg * kG, lower, upper));
  }
  // Released 0.42 m off its setpoint and 20 deg off its heading.
  const Flight f = fly(1, failed, Eigen::Vector3d(0.3, -0.2, 0.2), 20.0, 10.0);
  EXPECT_LT(f.position_error_m, 0.01);
  EXPECT_LT(std::abs(f.yaw_error_deg), 0.5);
  EXPECT_LT(f.rate_rad_s, 1e-2);
  EXPECT_LT(f.max_tilt_deg, 30.0);
  EXPECT_FALSE(f.saturated);
}

TEST(LqrFlight, TetracopterAndTwoAssemblySettle) {
  for (int level : {0, 2}) {
    const Flight f = fly(level, -1, Eigen::Vector3d(-0.3, 0.4, -0.2), -30.0, 10.0);
    EXPECT_LT(f.position_error_m, 0.01) << level;
    EXPECT_LT(std::abs(f.yaw_error_deg), 0.5) << level;
    EXPECT_FALSE(f.saturated) << level;
  }
}

}  // namespace
}  // namespace ftasim::engine
