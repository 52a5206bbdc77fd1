// Tests of engine/linearize: finite differences of the engine's dynamics against the analytic hover linearisation.
#include "engine/linearize.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/body_model.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;

BodyModel bare_body(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody b;
  b.level = level;
  return compile_body(s, b);
}

// The FD step's own error bound (FiniteDifferenceSteps): drag's u|u| biases the velocity
// columns by k h / m = 0.03 * 1e-6 / 0.74 = 4e-8 m/s^2 per m/s, 4e-9 of max|A| = g; rounding and
// the h^2 terms are far below. 1e-7 leaves a factor 25 over that bias.
constexpr double kFdTolerance = 1e-7;

TEST(Linearize, FiniteDifferencesOfTheEngineMatchTheAnalyticModel) {
  const assembly::ModuleSpec module;
  for (int level = 0; level <= 2; ++level) {
    const BodyModel body = bare_body(level);
    const LinearizationCheck c = check_hover_linearization(body, module);
    ASSERT_TRUE(c.analytic.hover.feasible) << level;
    EXPECT_LT(c.max_rel_diff, kFdTolerance) << "level " << level;
    // The hover is an equilibrium of the engine's own force models, friction and drag included.
    EXPECT_LT(c.hover_derivative.cwiseAbs().maxCoeff(), 1e-12 * kG) << level;
  }
}

TEST(Linearize, PerModuleHoverAgreesToo) {
  const assembly::ModuleSpec module;
  const BodyModel body = bare_body(1);
  assembly::HoverOptions options;
  const assembly::HoverPoint per_module = assembly::per_module_hover(module, 1);
  for (Eigen::Index j = 0; j < per_module.speed_rad_s.size(); ++j)
    options.preferred_F.push_back(per_module.speed_rad_s(j) * per_module.speed_rad_s(j));
  const LinearizationCheck c = check_hover_linearization(body, module, options);
  EXPECT_LT(c.max_rel_diff, kFdTolerance);
}

TEST(Linearize, GravityCouplingAndGyroscopicTermFromTheEngine) {
  // max_rel_diff is relative to max|A| = g; check the small entries on their own scale as well.
  const assembly::ModuleSpec module;
  const BodyModel body = bare_body(1);
  const LinearizationCheck c = check_hover_linearization(body, module);
  const auto& A_fd = c.fd.A;
  // z up: a positive pitch accelerates along +x of the body, a positive roll along -y.
  EXPECT_NEAR(A_fd(assembly::kVelU, assembly::kPitch), kG, 1e-8 * kG);
  EXPECT_NEAR(A_fd(assembly::kVelV, assembly::kRoll), -kG, 1e-8 * kG);
  // The minimum-norm hover of a 1-assembly has unequal speeds, so a net rotor momentum h and a
  // gyroscopic coupling I^-1 [h]x in the rate block, which the engine's rotor bank reproduces.
  const Eigen::Matrix3d gyro_an = c.analytic.A.block<3, 3>(assembly::kRateP, assembly::kRateP);
  const Eigen::Matrix3d gyro_fd = A_fd.block<3, 3>(assembly::kRateP, assembly::kRateP);
  ASSERT_GT(gyro_an.cwiseAbs().maxCoeff(), 1e-4);
  // Rate columns also carry the drag bias, k_rot h / I ~ 1e-4 * 1e-6 * 16 / 0.23 ~ 1e-8.
  EXPECT_LT((gyro_fd - gyro_an).cwiseAbs().maxCoeff(), 1e-5 * gyro_an.cwiseAbs().maxCoeff());
}

TEST(Linearize, DynamicsAwayFromHoverFollowNewtonEuler) {
  // One hand-checkable point off hover: yawed 90 deg and moving along body x with all rotors
  // stopped. The world velocity is then along +y, the body falls at g, and drag opposes u.
  const assembly::ModuleSpec module;
  const BodyModel body = bare_body(0);
  BodyDynamics f(body, module);
  assembly::StateVector x = assembly::StateVector::Zero();
  x(assembly::kYaw) = M_PI / 2;
  x(assembly::kVelU) = 2.0;
  const assembly::StateVector dx = f.derivative(x, Eigen::VectorXd::Zero(4));
  EXPECT_NEAR(dx(assembly::kPosX), 0.0, 1e-12);
  EXPECT_NEAR(dx(assembly::kPosY), 2.0, 1e-12);
  EXPECT_NEAR(dx(assembly::kVelW), -kG, 1e-12);
  EXPECT_NEAR(dx(assembly::kVelU), -module.drag.linear_N_per_m2s2[0] * 4.0 / body.mass_kg(), 1e-12);
  // Spinning about x and y at once: I dOmega/dt = -Omega x I Omega - drag (Euler's equations).
  // Without linear drag, so that the module centre's few millimetres from the com add nothing.
  assembly::ModuleSpec no_linear_drag = module;
  no_linear_drag.drag.linear_N_per_m2s2 = {0.0, 0.0, 0.0};
  BodyDynamics g(body, no_linear_drag);
  x.setZero();
  x(assembly::kRateP) = 1.0;
  x(assembly::kRateQ) = 2.0;
  const Eigen::Vector3d omega(1.0, 2.0, 0.0);
  const Eigen::Matrix3d& I = body.mass_G.inertia_kgm2;
  const Eigen::Vector3d rates = g.derivative(x, Eigen::VectorXd::Zero(4)).segment<3>(assembly::kRateP);
  const Eigen::Vector3d drag(-1e-4 * 1.0, -1e-4 * 4.0, 0.0);  // -k_rot p|p| of the one module
  EXPECT_NEAR((I * rates - (-omega.cross(I * omega) + drag)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace ftasim::engine
