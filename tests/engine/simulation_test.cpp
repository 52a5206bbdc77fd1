// Tests of engine/simulation: hover against the closed form, position hold, waypoints and determinism.
#include "engine/event_json.h"
#include "engine/simulation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;

scenario::Scenario hover(int level, double seconds) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody b;
  b.level = level;
  b.position_m = {0.0, 0.0, 3.0};
  s.initial = {b};
  s.sim.duration_s = seconds;
  return s;
}

void run(Simulation& sim) {
  while (!sim.finished()) sim.step();
}

TEST(Simulation, TetracopterHoversAtTheClosedFormSpeed) {
  // Four rotors, four equations: hover is unique. With the com on the axis and spins 1, 3 against
  // 2, 4, equal speeds balance every moment, so w0 = sqrt(m g / (k_T sum eta_j)).
  Simulation sim(hover(0, 3.0));
  run(sim);
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  const scenario::Scenario& s = sim.scenario();
  const double m = 0.740, eta_sum = 0.38 * 3 + 0.56;
  const double w0 = std::sqrt(m * kG / (s.module.rotor.k_thrust_N_per_rad2s2 * eta_sum));
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(sim.rotor_state().speed_rad_s[i], w0, 1e-3 * w0) << "rotor " << i;
  EXPECT_LT(sim.position_error_m(), 1e-6);
}

TEST(Simulation, ThrustToWeightIsOnePointNineFourAtThreeQuartersThrottle) {
  // PHYSICS.md: with the frame losses, T/W = 1.94 at 75 % throttle (w = 0.75 w_max).
  const scenario::Scenario s = hover(0, 0.01);
  const auto& r = s.module.rotor;
  const double w = 0.75 * r.speed_max_rad_s;
  const double eta_sum = r.efficiency[0] + r.efficiency[1] + r.efficiency[2] + r.efficiency[3];
  EXPECT_NEAR(eta_sum * r.k_thrust_N_per_rad2s2 * w * w / (0.740 * kG), 1.94, 0.01);
}

TEST(Simulation, AssembliesHoverWithTheirWeight) {
  for (int level = 1; level <= 2; ++level) {
    Simulation sim(hover(level, 2.0));
    run(sim);
    ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
    const double mass = assembly::assembly_mass(sim.scenario().module, level).total.mass_kg;
    double thrust = 0;
    const auto& r = sim.scenario().module.rotor;
    for (std::size_t i = 0; i < sim.rotors().size(); ++i) {
      const double w = sim.rotor_state().speed_rad_s[i];
      thrust += r.efficiency[static_cast<std::size_t>(sim.rotors().rotor_id()[i] % 4)] * r.k_thrust_N_per_rad2s2 * w * w;
    }
    EXPECT_NEAR(thrust, mass * kG, 1e-4 * mass * kG) << "level " << level;
    EXPECT_LT(sim.position_error_m(), 1e-4);
  }
}

TEST(Simulation, PositionHoldSettlesWithinOneCentimetre) {
  scenario::Scenario s = hover(0, 8.0);
  s.initial[0].position_m = {0.4, -0.3, 2.5};  // released 0.64 m from its setpoint
  s.initial[0].waypoints = {scenario::Waypoint{0.0, {0.0, 0.0, 3.0}, 30.0, {}}};
  Simulation sim(s);
  run(sim);
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  EXPECT_LT(sim.position_error_m(), 0.01);
  const Eigen::Matrix3d R = sim.body_state(0).q_WB.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)) * 180.0 / M_PI, 30.0, 0.5);  // yaw reached
}

TEST(Simulation, LqrHoldsPositionToo) {
  for (int level = 0; level <= 2; ++level) {
    scenario::Scenario s = hover(level, 10.0);
    s.controller.type = scenario::ControllerType::Lqr;
    s.initial[0].waypoints = {scenario::Waypoint{0.0, {0.3, -0.2, 3.3}, 20.0, {}}};
    Simulation sim(s);
    run(sim);
    ASSERT_EQ(sim.status(), engine::RunStatus::Ok) << "level " << level;
    EXPECT_LT(sim.position_error_m(), 0.01) << "level " << level;
  }
}

TEST(Simulation, SameScenarioGivesTheSameTrajectoryBitForBit) {
  scenario::Scenario s = hover(1, 2.0);
  s.initial[0].waypoints = {scenario::Waypoint{0.5, {0.5, 0.2, 3.2}, 10.0, {}}};
  Simulation a(s), b(s);
  run(a);
  run(b);
  const BodyState sa = a.body_state(0), sb = b.body_state(0);
  EXPECT_EQ(sa.com_W, sb.com_W);
  EXPECT_EQ(sa.q_WB.coeffs(), sb.q_WB.coeffs());
  for (std::size_t i = 0; i < a.rotors().size(); ++i) EXPECT_EQ(a.rotor_state().speed_rad_s[i], b.rotor_state().speed_rad_s[i]);
}

scenario::Scenario manoeuvre(scenario::Representation representation, double physics_rate_hz) {
  scenario::Scenario s = hover(1, 10.0);
  s.assembly.representation = representation;
  s.initial[0].waypoints = {scenario::Waypoint{0.5, {1.0, 0.5, 3.5}, 20.0, {}},
                            scenario::Waypoint{4.0, {-0.5, 1.0, 3.0}, -30.0, {}},
                            scenario::Waypoint{7.0, {0.0, 0.0, 3.0}, 0.0, {}}};
  s.sim.physics_rate_hz = physics_rate_hz;
  return s;
}

// Largest distance between the two representations' trajectories over a 10 s manoeuvre.
double representation_gap_m(double physics_rate_hz) {
  Simulation collapsed(manoeuvre(scenario::Representation::Collapsed, physics_rate_hz));
  Simulation links(manoeuvre(scenario::Representation::Links, physics_rate_hz));
  double worst = 0.0;
  while (!collapsed.finished()) {
    collapsed.step();
    links.step();
    worst = std::max(worst, (collapsed.body_position_W(0) - links.body_position_W(0)).norm());
  }
  EXPECT_EQ(collapsed.status(), engine::RunStatus::Ok);
  EXPECT_EQ(links.status(), engine::RunStatus::Ok);
  return worst;
}

TEST(Simulation, RepresentationsAgreeWithinTheIntegrationError) {
  // The same rigid body integrated two ways (one base; a base with fixed links loaded module by
  // module): their difference is integration error, first order in dt like Bullet's integrator.
  const double coarse = representation_gap_m(1000.0), fine = representation_gap_m(2000.0);
  EXPECT_LT(coarse, 1e-3);  // over a 2 m tour
  EXPECT_GT(coarse, 0.0);   // two genuinely different computations
  EXPECT_LT(fine, 0.65 * coarse);
  EXPECT_GT(fine, 0.35 * coarse);
}

TEST(Simulation, EachWaypointIsReportedOnceWhenItTakesOver) {
  scenario::Scenario s = hover(0, 3.0);
  s.initial[0].waypoints = {scenario::Waypoint{0.0, {0, 0, 3.0}, 0.0, {}}, scenario::Waypoint{1.0, {0.2, 0, 3.0}, 0.0, {}},
                            scenario::Waypoint{2.0, {0.2, 0.2, 3.0}, 0.0, {}}};
  Simulation sim(s);
  run(sim);
  std::vector<std::string> waypoints;
  for (const Event& ev : sim.take_events())
    if (std::holds_alternative<event::Waypoint>(ev)) waypoints.push_back(event_json(ev));
  ASSERT_EQ(waypoints.size(), 3u);
  EXPECT_NE(waypoints[0].find("\"t\":0,"), std::string::npos) << waypoints[0];
  EXPECT_NE(waypoints[1].find("\"t\":1,"), std::string::npos) << waypoints[1];
  EXPECT_NE(waypoints[2].find("\"waypoint\":2"), std::string::npos) << waypoints[2];
  // A first waypoint after the start is reported when it takes over, not at t = 0.
  s.initial[0].waypoints.erase(s.initial[0].waypoints.begin());
  Simulation later(s);
  run(later);
  std::size_t n = 0;
  for (const Event& ev : later.take_events())
    if (const std::string e = event_json(ev); e.find("\"type\":\"waypoint\"") != std::string::npos) {
      EXPECT_EQ(n == 0, e.find("\"t\":1,") != std::string::npos) << e;
      ++n;
    }
  EXPECT_EQ(n, 2u);
}

TEST(Simulation, ADropFromLowHoverCrashes) {
  scenario::Scenario s = hover(0, 3.0);
  s.initial[0].position_m = {0.0, 0.0, 0.5};
  s.initial[0].waypoints = {scenario::Waypoint{0.0, {0.0, 0.0, -2.0}, 0.0, {}}};  // commanded into the ground
  Simulation sim(s);
  run(sim);
  EXPECT_EQ(sim.status(), engine::RunStatus::Crashed);
  EXPECT_LT(sim.time_s(), 3.0);
  const auto events = sim.take_events();
  ASSERT_FALSE(events.empty());
  const auto* end = std::get_if<event::End>(&events.back());
  ASSERT_NE(end, nullptr) << event_json(events.back());
  EXPECT_EQ(end->status, RunStatus::Crashed);
  EXPECT_EQ(end->body, BodyId{0});
  EXPECT_NE(event_json(events.back()).find("\"status\":\"crashed\""), std::string::npos);
}

}  // namespace
}  // namespace ftasim::engine
