// Tests of engine/simulation's ground contact: every collider counts, the approach speed, landing, take-off, crashes among flying bodies.
#include "engine/simulation.h"

#include <cmath>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "engine/event_json.h"
#include "tests/engine/test_scenarios.h"
#include "engine/initial_contacts.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;
constexpr double kSpeedTolerance_m_s = 1.5 * kG * 1e-3 + 1e-4;  // at the default 1 kHz step (see its use)

void run(Simulation& sim, std::vector<Event>& events) {
  while (!sim.finished()) {
    sim.step();
    for (Event& e : sim.take_events()) events.push_back(std::move(e));
  }
}

using testing::of_type;

using testing::rotors_off;

// A body in free fall: no drag, ideal motors that stop at once, no idle speed.
scenario::Scenario falling_tetracopter(double drop_m, double pitch_deg = 0.0) {
  scenario::Scenario s;
  s.module.drag.linear_N_per_m2s2 = {0, 0, 0};
  s.module.drag.angular_Nm_per_rad2s2 = {0, 0, 0};
  s.module.rotor.motor_time_constant_s = 0.0;
  s.module.rotor.speed_min_rad_s = 0.0;
  scenario::InitialBody b;
  b.rpy_deg = {0.0, pitch_deg, 0.0};
  b.position_m = {0.0, 0.0, resting_centre_height_m(s.module, 0, b.rpy_deg) + drop_m};
  s.initial = {b};
  s.sim.duration_s = 2.0;
  rotors_off(s);
  return s;
}

TEST(SimulationGround, ANonBaseLinkTouchingTheGroundIsAContact) {
  // A 1-assembly pitched 60 degrees first touches with a module that is not the links body's
  // base: it must crash when the collapsed body does, not fly on until it tips over.
  double t_crash[2] = {0, 0};
  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    scenario::Scenario s;
    s.assembly.level = 1;
    s.assembly.representation = representation;
    scenario::InitialBody b;
    b.level = 1;
    b.position_m = {0.0, 0.0, 1.5};
    b.rpy_deg = {0.0, -60.0, 0.0};
    s.initial = {b};
    s.sim.duration_s = 3.0;
    rotors_off(s);
    Simulation sim(s);
    std::vector<Event> events;
    run(sim, events);
    EXPECT_EQ(sim.status(), RunStatus::Crashed);
    ASSERT_EQ(of_type<event::Crashed>(events).size(), 1u);
    t_crash[representation == scenario::Representation::Links] = sim.time_s();
  }
  EXPECT_LT(t_crash[0], 0.6);
  EXPECT_NEAR(t_crash[1], t_crash[0], 1.5e-3);  // the same contact, within a step
}

TEST(SimulationGround, TheContactSpeedIsTheFreeFallSpeed) {
  // The speed just before the contact, not after the solver stopped the body: sqrt(2 g h) for a
  // drop of h (the collider's margin touches first, at z = 0, in both).
  for (const double h : {0.3, 1.3}) {
    Simulation sim(falling_tetracopter(h));
    std::vector<Event> events;
    run(sim, events);
    const auto crashes = of_type<event::Crashed>(events);
    ASSERT_EQ(crashes.size(), 1u) << h;
    const double expected = std::sqrt(2.0 * kG * h);
    // At most one and a half steps of gravity (g dt) short: the state measured from is up to one
    // step before the touch, and Bullet's semi-implicit Euler (v first, then x with the new v)
    // reaches a height half a step's speed later than the continuous fall.
    EXPECT_NEAR(crashes[0].speed_m_s, expected, kSpeedTolerance_m_s) << h;
    EXPECT_NEAR(crashes[0].t_s, std::sqrt(2.0 * h / kG), 1.5e-3) << h;
    EXPECT_LT(crashes[0].tilt_deg, 1e-6);
    EXPECT_EQ(sim.status(), RunStatus::Crashed);
    const auto* end = std::get_if<event::End>(&events.back());
    ASSERT_NE(end, nullptr);
    EXPECT_EQ(end->why, fmt::format("ground contact at {:.2f} m/s", crashes[0].speed_m_s));
  }
}

TEST(SimulationGround, ASlowLevelTouchdownIsALandingAndAFasterOneACrash) {
  // sim.landing_speed_m_s 0.5: a drop of 1 cm arrives at 0.44 m/s, one of 2 cm at 0.63 m/s.
  {
    Simulation sim(falling_tetracopter(0.01));
    std::vector<Event> events;
    run(sim, events);
    EXPECT_EQ(sim.status(), RunStatus::Ok);
    const auto landed = of_type<event::Landed>(events);
    ASSERT_EQ(landed.size(), 1u);
    EXPECT_NEAR(landed[0].speed_m_s, std::sqrt(2.0 * kG * 0.01), kSpeedTolerance_m_s);
    EXPECT_TRUE(of_type<event::Crashed>(events).empty());
    EXPECT_TRUE(of_type<event::TookOff>(events).empty());  // it stays down: no bounce counts as a take-off
    EXPECT_EQ(sim.bodies_landed(), 1);
    EXPECT_EQ(sim.bodies_crashed(), 0);
  }
  {
    Simulation sim(falling_tetracopter(0.02));
    std::vector<Event> events;
    run(sim, events);
    EXPECT_EQ(sim.status(), RunStatus::Crashed);
    EXPECT_TRUE(of_type<event::Landed>(events).empty());
    EXPECT_EQ(sim.bodies_crashed(), 1);
  }
  {
    // Slow enough, but tilted 20 degrees (sim.landing_tilt_deg 15): a crash.
    Simulation sim(falling_tetracopter(0.01, 20.0));
    std::vector<Event> events;
    run(sim, events);
    const auto crashes = of_type<event::Crashed>(events);
    ASSERT_EQ(crashes.size(), 1u);
    EXPECT_NEAR(crashes[0].tilt_deg, 20.0, 1e-6);
    EXPECT_LT(crashes[0].speed_m_s, 0.5);
  }
}

scenario::Scenario takeoff_and_land() {
  scenario::Scenario s;
  scenario::InitialBody b;
  b.on_ground = true;
  b.position_m = {0.0, 0.0, resting_centre_height_m(s.module, 0, b.rpy_deg)};
  b.waypoints = {scenario::Waypoint{1.0, {0.0, 0.0, 1.5}, 0.0, {}},
                 scenario::Waypoint{4.0, {1.0, 0.0, 1.5}, 0.0, {}},
                 scenario::Waypoint{7.0, {1.0, 0.0, 1.5}, 0.0, {}, true}};
  s.initial = {b};
  s.sim.duration_s = 16.0;
  return s;
}

TEST(SimulationGround, ABodyTakesOffFliesAndLandsWhereItIsTold) {
  Simulation sim(takeoff_and_land());
  ASSERT_EQ(sim.flight(0).phase, BodyPhase::Resting);
  // Resting at the start: its rotors idle, nothing lifts it before its first waypoint.
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(sim.rotor_state().speed_rad_s[i], sim.rotor_state().lower_rad_s[i]);
  std::vector<Event> events;
  while (!sim.finished()) {
    sim.step();
    if (sim.time_s() < 1.0) {
      ASSERT_EQ(sim.flight(0).phase, BodyPhase::Resting) << sim.time_s();
    }
    for (Event& e : sim.take_events()) events.push_back(std::move(e));
  }
  EXPECT_EQ(sim.status(), RunStatus::Ok);
  const auto took_off = of_type<event::TookOff>(events);
  const auto landed = of_type<event::Landed>(events);
  ASSERT_EQ(took_off.size(), 1u);
  ASSERT_EQ(landed.size(), 1u);
  EXPECT_GE(took_off[0].t_s, 1.0);
  EXPECT_LT(took_off[0].t_s, 1.5);
  // The descent from 1.5 m at half the landing speed: about 6 s after the landing waypoint.
  EXPECT_GT(landed[0].t_s, 7.0 + 1.5 / 0.25 * 0.8);
  EXPECT_NEAR(landed[0].speed_m_s, 0.25, 0.08);
  EXPECT_LT(landed[0].tilt_deg, 3.0);
  EXPECT_TRUE(of_type<event::Crashed>(events).empty());
  EXPECT_EQ(sim.bodies_landed(), 1);
  const Eigen::Vector3d p = sim.body_position_W(0);
  EXPECT_NEAR(p.x(), 1.0, 0.05);
  EXPECT_NEAR(p.z(), resting_centre_height_m(sim.scenario().module, 0, {0, 0, 0}), 2e-3);
  // Landed: the rotors idle again.
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(sim.rotor_state().speed_rad_s[i], sim.rotor_state().lower_rad_s[i], 1e-6);
}

TEST(SimulationGround, ABodyOnTheGroundWithNowhereToGoStaysThere) {
  scenario::Scenario s = takeoff_and_land();
  s.initial[0].waypoints.clear();
  s.sim.duration_s = 2.0;
  Simulation sim(s);
  std::vector<Event> events;
  run(sim, events);
  EXPECT_EQ(sim.status(), RunStatus::Ok);
  EXPECT_EQ(events.size(), 2u);  // start and end
  EXPECT_EQ(sim.bodies_landed(), 1);
  EXPECT_LT(std::abs(sim.body_state(0).velocity_W.z()), 1e-3);
}

// Four free Tetracopters of a level-1 target, far apart; body 2 is sent into the ground.
scenario::Scenario one_dives(bool stop_on_crash) {
  scenario::Scenario s;
  s.assembly.level = 1;
  for (int i = 0; i < 4; ++i) {
    scenario::InitialBody b;
    b.first_module = i;
    b.position_m = {3.0 * i, 0.0, 2.0};
    if (i == 2) b.waypoints = {scenario::Waypoint{0.5, {6.0, 0.0, -3.0}, 0.0, {}}};
    s.initial.push_back(b);
  }
  s.sim.duration_s = 4.0;
  s.sim.stop_on_crash = stop_on_crash;
  return s;
}

TEST(SimulationGround, ACrashedBodyLiesStillWhileTheOthersFlyOn) {
  Simulation sim(one_dives(false));
  std::vector<Event> events;
  run(sim, events);
  const auto crashes = of_type<event::Crashed>(events);
  ASSERT_EQ(crashes.size(), 1u);
  EXPECT_EQ(crashes[0].body, BodyId{2});
  EXPECT_GT(crashes[0].speed_m_s, 0.5);
  EXPECT_EQ(sim.time_s(), 4.0);  // the others flew on to the end
  EXPECT_EQ(sim.status(), RunStatus::Crashed);
  EXPECT_EQ(sim.bodies_crashed(), 1);
  const auto* end = std::get_if<event::End>(&events.back());
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->why, "the planned duration was reached");
  for (int b = 0; b < 4; ++b) {
    const BodyDesign& body = sim.body(b);
    if (b == 2) {
      EXPECT_EQ(sim.flight(b).phase, BodyPhase::Crashed);
      for (std::size_t i = body.rotor_begin; i < body.rotor_end; ++i) {
        EXPECT_EQ(sim.rotor_state().upper_rad_s[i], 0.0);
        EXPECT_LT(sim.rotor_state().speed_rad_s[i], 1e-3);  // stopped through the motor lag
        EXPECT_FALSE(sim.rotor_state().has_fault(i));            // a crash is not a rotor fault
      }
      EXPECT_LT(sim.body_state(b).velocity_W.norm(), 0.05);
      continue;
    }
    EXPECT_EQ(sim.flight(b).phase, BodyPhase::Flying);
    EXPECT_LT((sim.body_position_W(b) - Eigen::Vector3d(3.0 * b, 0.0, 2.0)).norm(), 0.01) << b;
  }
}

TEST(SimulationGround, StopOnCrashEndsTheRunAtTheFirstCrash) {
  Simulation sim(one_dives(true));
  std::vector<Event> events;
  run(sim, events);
  const auto crashes = of_type<event::Crashed>(events);
  ASSERT_EQ(crashes.size(), 1u);
  EXPECT_EQ(sim.time_s(), crashes[0].t_s);
  EXPECT_LT(sim.time_s(), 4.0);
  const auto* end = std::get_if<event::End>(&events.back());
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->status, RunStatus::Crashed);
  EXPECT_EQ(end->body, BodyId{2});
}

}  // namespace
}  // namespace ftasim::engine
