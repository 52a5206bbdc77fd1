// Tests that Simulation builds each body's LQR from the scenario's controller.lqr weights (Bryson's rule).
#include "engine/simulation.h"

#include <cmath>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;
constexpr double kRad = M_PI / 180.0;

scenario::Scenario lqr_hover(double seconds) {
  scenario::Scenario s;
  s.assembly.level = 1;
  scenario::InitialBody b;
  b.level = 1;
  b.position_m = {0.0, 0.0, 2.0};
  s.initial = {b};
  s.controller.type = scenario::ControllerType::Lqr;
  s.sim.duration_s = seconds;
  return s;
}

double inv_sq(double size) { return 1.0 / (size * size); }

TEST(SimulationLqrSpec, TheWeightsOfTheSpecAreTheControllersQAndR) {
  scenario::Scenario s = lqr_hover(0.01);
  s.controller.lqr = {0.05, 0.2, 2.5, 10.0, 40.0, 0.25, 0.8};
  const Simulation sim(s);
  ASSERT_TRUE(sim.body(0).lqr.has_value());
  EXPECT_FALSE(sim.body(0).pid.has_value());
  const LqrDesign& d = sim.body(0).lqr->design();
  // State order: position (3), roll pitch yaw, velocity (3), body rates (3).
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(d.Q(i, i), inv_sq(0.05)) << i;
    EXPECT_DOUBLE_EQ(d.Q(6 + i, 6 + i), inv_sq(0.2)) << i;
    EXPECT_DOUBLE_EQ(d.Q(9 + i, 9 + i), inv_sq(40.0 * kRad)) << i;
  }
  EXPECT_DOUBLE_EQ(d.Q(3, 3), inv_sq(2.5 * kRad));
  EXPECT_DOUBLE_EQ(d.Q(4, 4), inv_sq(2.5 * kRad));
  EXPECT_DOUBLE_EQ(d.Q(5, 5), inv_sq(10.0 * kRad));
  EXPECT_EQ((d.Q - Eigen::Matrix<double, 12, 12>(d.Q.diagonal().asDiagonal())).norm(), 0.0);
  EXPECT_DOUBLE_EQ(d.R(0, 0), inv_sq(0.25 * sim.body(0).model.mass_kg() * kG));

  // Against the defaults: the torque weights scale by (0.5 / 0.8)^2, the gains change.
  const Simulation plain(lqr_hover(0.01));
  const LqrDesign& d0 = plain.body(0).lqr->design();
  EXPECT_DOUBLE_EQ(d0.Q(0, 0), inv_sq(0.1));
  for (int k = 1; k < 4; ++k) EXPECT_NEAR(d.R(k, k) / d0.R(k, k), inv_sq(0.8 / 0.5), 1e-12) << k;
  EXPECT_GT((d.K - d0.K).norm(), 0.1 * d0.K.norm());
  // A tighter position size gives a stiffer position loop (x gain to the roll / pitch torques).
  const double stiff = d.K.block<3, 3>(0, 0).norm(), plain_stiff = d0.K.block<3, 3>(0, 0).norm();
  EXPECT_GT(stiff, plain_stiff);
}

TEST(SimulationLqrSpec, OnlyTheLqrTypeUsesTheWeights) {
  scenario::Scenario s = lqr_hover(0.01);
  s.controller.type = scenario::ControllerType::Pid;
  s.controller.lqr.position_m = 0.05;
  const Simulation sim(s);
  EXPECT_FALSE(sim.body(0).lqr.has_value());
  EXPECT_TRUE(sim.body(0).pid.has_value());
}

TEST(SimulationLqrSpec, ChangedWeightsStillHoldTheSetpoint) {
  scenario::Scenario s = lqr_hover(6.0);
  s.controller.lqr = {0.05, 0.2, 2.5, 10.0, 40.0, 0.25, 0.8};
  s.initial[0].waypoints = {scenario::Waypoint{0.0, {0.2, -0.1, 2.2}, 10.0, {}}};
  Simulation sim(s);
  while (!sim.finished()) sim.step();
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  EXPECT_LT(sim.position_error_m(), 0.01);
}

}  // namespace
}  // namespace ftasim::engine
