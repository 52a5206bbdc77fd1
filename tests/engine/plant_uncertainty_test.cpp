// Tests of the true plant against the controller's model (`uncertainty`, `wind`): weaker rotors flown at the speeds their true constant asks, a steady wind held by the tilt its drag needs, nominal values changing nothing.
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/gravity.h"
#include "engine/simulation.h"
#include "test_scenarios.h"

namespace ftasim::engine {
namespace {

scenario::Scenario hover(double seconds) {
  scenario::Scenario s = testing::scenario_of_level(0);
  s.initial[0].position_m = {0.0, 0.0, 2.0};
  s.sim.duration_s = seconds;
  return s;
}

double mean_speed(const Simulation& sim) {
  double sum = 0.0;
  for (std::size_t i = 0; i < sim.rotor_state().size(); ++i) sum += sim.rotor_state().speed_rad_s[i];
  return sum / static_cast<double>(sim.rotor_state().size());
}

void fly(Simulation& sim) {
  while (!sim.finished()) sim.step();
}

// Every rotor's true thrust constant 10 % below the model's: the controller, which counts with the
// nominal one, ends up at the speeds the true constant needs, 1/sqrt(0.9) above the nominal hover.
// Its position integral trims only within 5 cm of the setpoint (engine/pid_controller.cpp), so
// the proportional term holds the rest: the module sags until kp e = g (1/0.9 - 1).
TEST(PlantUncertainty, WeakerRotorsAreFlownFasterAtTheSameAltitude) {
  const scenario::Scenario nominal = hover(20.0);
  scenario::Scenario weak = nominal;
  scenario::ModuleUncertainty u;
  u.thrust_factor = {0.9, 0.9, 0.9, 0.9};
  weak.uncertainty.modules = {u};
  Simulation a(nominal), b(weak);
  fly(a);
  fly(b);
  ASSERT_EQ(b.status(), RunStatus::Ok);
  EXPECT_NEAR(mean_speed(b) / mean_speed(a), 1.0 / std::sqrt(0.9), 1e-3);
  const double kp = nominal.controller.pid.position_kp_per_s2;
  EXPECT_NEAR(b.position_error_m(), assembly::kGravity_m_s2 * (1.0 / 0.9 - 1.0) / kp, 1e-3);
  EXPECT_LT(a.position_error_m(), 1e-3);
  // The controller's thrust command is the nominal model's: it asks for more than the weight.
  const double weight_N = b.body(0).model.mass_kg() * assembly::kGravity_m_s2;
  EXPECT_NEAR(b.flight(0).wrench_cmd[0] / weight_N, 1.0 / 0.9, 2e-3);
}

// A steady 3 m/s wind along x: the module leans into it, the thrust's horizontal part equal to the
// drag at 3 m/s air speed (k u^2), its vertical part the weight; blown downwind until the
// proportional term balances the drag (the integral trims within 5 cm only): m kp e = k u^2.
TEST(PlantUncertainty, ASteadyWindIsHeldByTheTiltItsDragNeeds) {
  scenario::Scenario s = hover(20.0);
  s.wind.velocity_m_s = {3.0, 0.0, 0.0};
  Simulation sim(s);
  fly(sim);
  ASSERT_EQ(sim.status(), RunStatus::Ok);
  const BodyState st = sim.body_state(0);
  const Eigen::Vector3d thrust_axis = st.q_WB * Eigen::Vector3d::UnitZ();
  const double drag_N = s.module.drag.linear_N_per_m2s2[0] * 9.0;
  const double weight_N = sim.body(0).model.mass_kg() * assembly::kGravity_m_s2;
  // Leaning into the wind (towards -x) by atan(drag / weight).
  EXPECT_LT(thrust_axis.x(), 0.0);
  EXPECT_NEAR(std::atan2(-thrust_axis.x(), thrust_axis.z()), std::atan2(drag_N, weight_N), 0.02 * std::atan2(drag_N, weight_N));
  const double kp = s.controller.pid.position_kp_per_s2;
  EXPECT_NEAR(sim.body_position_W(0).x(), drag_N / (sim.body(0).model.mass_kg() * kp), 0.01 * drag_N / (sim.body(0).model.mass_kg() * kp));
}

// Nominal uncertainty entries and a zero wind fly exactly as none.
TEST(PlantUncertainty, NominalValuesChangeNothing) {
  const scenario::Scenario none = hover(2.0);
  scenario::Scenario given = none;
  given.uncertainty.modules = {scenario::ModuleUncertainty{}};
  given.wind.velocity_m_s = {0.0, 0.0, 0.0};
  Simulation a(none), b(given);
  fly(a);
  fly(b);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

}  // namespace
}  // namespace ftasim::engine
