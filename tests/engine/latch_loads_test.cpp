// Tests of engine/latch_loads: a steady hover carries the static top case's loads, in a manoeuvre every module is moved by its own loads and its latches as Bullet moves its link, only whole groups in free flight are solved, and the flight is the same with or without them.
#include "engine/latch_loads.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/gravity.h"
#include "assembly/module_spec.h"
#include "assembly/port_loads.h"
#include "assembly/rotor_set.h"
#include "assembly/truss_loads.h"
#include "assembly/tube_section.h"
#include "engine/drag.h"
#include "engine/initial_contacts.h"
#include "test_scenarios.h"

namespace ftasim::engine {
namespace {

using testing::scenario_of_level;

scenario::Scenario hovering(int level, scenario::Representation representation) {
  scenario::Scenario s = scenario_of_level(level);
  s.assembly.representation = representation;
  s.initial[0].position_m = {0.0, 0.0, 3.0};
  s.sim.duration_s = 4.0;
  s.outputs.latch_loads = true;
  return s;
}

// Steps to the next record step.
void step_to_record(Simulation& sim) {
  do sim.step();
  while (!sim.record_due());
}

// The static top case of the 2-assembly with the thrusts and reaction couples the flight's rotors
// have, built with assembly/'s static functions: a joint load vector of the whole truss, and one
// of module `b`'s own loads only.
struct StaticHover {
  assembly::Truss truss;
  std::vector<Eigen::Vector3d> all;
  std::vector<std::vector<Eigen::Vector3d>> own;  // per module
};
StaticHover static_hover(const Simulation& sim, int level) {
  const assembly::ModuleSpec& spec = sim.scenario().module;
  StaticHover h;
  h.truss = assembly::assembly_truss(spec.geometry.submodule_edge_m, level);
  const auto modules = static_cast<std::size_t>(assembly::modules_in_level(level));
  h.all = assembly::weight_joint_loads(spec, level, h.truss);
  const assembly::TrussJointIndex index(h.truss);
  const Eigen::Vector3d down(0, 0, -assembly::kGravity_m_s2);
  h.own.assign(modules, std::vector<Eigen::Vector3d>(h.truss.joints_m.size(), Eigen::Vector3d::Zero()));
  for (std::size_t m = 0; m < modules; ++m)
    for (const assembly::JointMass& j : assembly::module_joint_masses(spec, level, h.truss, index, static_cast<int>(m), true))
      h.own[m][static_cast<std::size_t>(j.joint)] += j.mass_kg * down;
  const std::vector<assembly::Rotor> rotors = assembly::assembly_rotors(spec, level);
  const BodyDesign& d = sim.body(0);
  const RotorState& rs = sim.rotor_state();
  for (std::size_t j = 0; j < rotors.size(); ++j) {
    const double w = rs.speed_rad_s[d.rotor_begin + j];
    const double thrust = rotors[j].efficiency * spec.rotor.k_thrust_N_per_rad2s2 * w * w;
    const double reaction = -rotors[j].spin * (spec.rotor.k_drag_Nm_per_rad2s2 * w * w + spec.rotor.k_friction_Nm_s_per_rad * w);
    const int m = static_cast<int>(j / 4), sub = static_cast<int>(j % 4);
    for (auto* loads : {&h.all, &h.own[j / 4]}) {
      assembly::add_submodule_force(h.truss, level, m, sub, rotors[j].pos_m, thrust * rotors[j].axis, *loads);
      assembly::add_submodule_couple(h.truss, level, m, sub, reaction, *loads);
    }
  }
  return h;
}

TEST(LatchLoads, ASteadyHoverCarriesTheStaticTopCaseWithTheSameThrusts) {
  const scenario::Scenario s = hovering(2, scenario::Representation::Links);
  Simulation sim(s);
  LatchLoads loads(sim.scenario());
  while (sim.time_s() < 2.0) sim.step();
  step_to_record(sim);
  loads.compute(sim);
  ASSERT_EQ(loads.rows().size(), assembly::assembly_ports(2).size());

  const StaticHover h = static_hover(sim, 2);
  const assembly::TrussSolver solver(h.truss, assembly::tube_section(s.module.tube).axial_stiffness_N,
                                     assembly::base_supports(h.truss, 2), assembly::fractal_elimination_order(h.truss, 2));
  const assembly::TrussSolution solution = solver.solve(h.all);
  const std::vector<assembly::PortLoad> ports = assembly::port_loads(h.truss, solution, 2);
  ASSERT_EQ(ports.size(), loads.rows().size());
  const Eigen::Matrix3d R_BW = sim.body_state(0).q_WB.conjugate().toRotationMatrix();
  double largest = 0.0;
  for (const auto& p : ports) largest = std::max(largest, p.axial_max_N);
  ASSERT_GT(largest, 0.1);  // a module's rotors lift about its own weight: small, not zero
  for (std::size_t p = 0; p < ports.size(); ++p) {
    const LatchLoadRow& row = loads.rows()[p];
    EXPECT_EQ(row.port, static_cast<int>(p));
    EXPECT_EQ(row.module_a, ports[p].port.module_a.value);
    EXPECT_EQ(row.module_b, ports[p].port.module_b.value);
    const Eigen::Vector3d expected = ports[p].force_N + h.own[static_cast<std::size_t>(row.module_b)][static_cast<std::size_t>(ports[p].joint)];
    EXPECT_LT((R_BW * row.force_W - expected).norm(), 1e-6 * largest) << "port " << p;
    EXPECT_NEAR(row.axial_max_N, ports[p].axial_max_N, 1e-6 * largest) << "port " << p;
  }
  EXPECT_LT(loads.max_residual_N(), 1e-9 * sim.body(0).model.mass_kg() * assembly::kGravity_m_s2);
}

// A manoeuvre (a roll, pitch and yaw step and back) of a 2-assembly with a payload in the links
// representation: module i's own loads (its weight, its rotors' thrust, its drag) and its latches'
// forces add up to m_i a_i, a_i its link's acceleration as Bullet moves it (its com where Bullet
// holds the link, the base's measured accelerations), m_i the link's mass in Bullet.
TEST(LatchLoads, InAManoeuvreEveryModuleIsMovedByItsOwnLoadsAndItsLatches) {
  scenario::Scenario s = hovering(2, scenario::Representation::Links);
  s.initial[0].guidance = scenario::Guidance::Attitude;
  scenario::Waypoint w0, w1, w2;
  w0.position_m = w1.position_m = w2.position_m = {0.0, 0.0, 3.0};
  w1.t_s = 0.3;
  w1.rpy_deg = {8.0, -5.0, 20.0};
  w2.t_s = 1.0;
  s.initial[0].waypoints = {w0, w1, w2};
  s.payloads.push_back(scenario::Payload{"box", 2.0, 15, 4});
  Simulation sim(s);
  LatchLoads loads(sim.scenario());
  const PhysicsWorld& world = sim.world();
  const int body = sim.body(0).world_index;
  const std::size_t modules = 16;
  double largest_rate = 0.0, largest_latch = 0.0;
  int checked = 0;
  while (sim.time_s() < 1.6) {
    while ((sim.steps() + 1) % sim.model().record_every != 0) sim.step();
    // The step before a record: the links' places and the state as it begins.
    std::vector<PhysicsWorld::ModuleReadback> link(modules);
    for (std::size_t i = 0; i < modules; ++i) link[i] = world.module_readback(body, static_cast<int>(i));
    const BodyState before = sim.body_state(0);
    sim.step();
    ASSERT_TRUE(sim.record_due());
    const BodyState after = sim.body_state(0);
    loads.compute(sim);
    ASSERT_EQ(loads.rows().size(), assembly::assembly_ports(2).size());
    const double dt = sim.dt_s();
    // The base (module 0's link): its velocity from the body's, its acceleration over the step.
    const Eigen::Vector3d base_after = world.module_readback(body, 0).com_W;
    const Eigen::Vector3d v0 = before.velocity_W + before.omega_W.cross(link[0].com_W - before.com_W);
    const Eigen::Vector3d v1 = after.velocity_W + after.omega_W.cross(base_after - after.com_W);
    const Eigen::Vector3d a0 = (v1 - v0) / dt, alpha = (after.omega_W - before.omega_W) / dt, omega = before.omega_W;
    const Eigen::Matrix3d R0 = before.q_WB.toRotationMatrix();
    const BodyDesign& d = sim.body(0);
    for (std::size_t i = 0; i < modules; ++i) {
      const Eigen::Vector3d r = link[i].com_W - link[0].com_W;
      const Eigen::Vector3d a_i = a0 + alpha.cross(r) + omega.cross(omega.cross(r));
      // Its own loads: weight, its four rotors' thrust, its drag at the air speed it began with.
      Eigen::Vector3d own = link[i].mass_kg * Eigen::Vector3d(0, 0, -assembly::kGravity_m_s2);
      const Wrench rotors = sim.rotors().body_wrench(sim.rotor_state(), d.rotor_begin + 4 * i, d.rotor_begin + 4 * i + 4,
                                                     R0.transpose() * omega);
      const Wrench drag = body_drag(std::span(&d.model.module_centres_B[i], 1), s.module.drag, R0.transpose() * before.velocity_W,
                                    R0.transpose() * omega);
      own += R0 * (rotors.force_B + drag.force_B);
      Eigen::Vector3d latches = Eigen::Vector3d::Zero();
      for (const LatchLoadRow& row : loads.rows()) {
        if (row.module_a == static_cast<int>(i)) latches += row.force_W;
        if (row.module_b == static_cast<int>(i)) latches -= row.force_W;
      }
      largest_latch = std::max(largest_latch, latches.norm());
      const double weight = link[i].mass_kg * assembly::kGravity_m_s2;
      EXPECT_LT((own + latches - link[i].mass_kg * a_i).norm(), 1e-9 * weight) << "t " << sim.time_s() << " module " << i;
    }
    largest_rate = std::max(largest_rate, omega.norm());
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(largest_rate, 0.3) << "the manoeuvre turns the body";
  EXPECT_GT(largest_latch, 5.0);
}

// The collapsed representation (one rigid base) and the links one fly the same manoeuvre to
// within the integration error; their latch loads agree as closely.
TEST(LatchLoads, BothRepresentationsGiveTheSameLoads) {
  std::vector<std::vector<LatchLoadRow>> rows;
  for (const auto rep : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    scenario::Scenario s = hovering(1, rep);
    scenario::Waypoint w0, w1;
    w0.position_m = {0.0, 0.0, 3.0};
    w1.t_s = 0.2;
    w1.position_m = {0.5, -0.3, 3.4};
    w1.yaw_deg = 25.0;
    s.initial[0].waypoints = {w0, w1};
    Simulation sim(s);
    LatchLoads loads(sim.scenario());
    while (sim.time_s() < 0.6) sim.step();
    step_to_record(sim);
    loads.compute(sim);
    rows.push_back(loads.rows());
    EXPECT_LT(loads.max_residual_N(), 1e-8 * sim.body(0).model.mass_kg() * assembly::kGravity_m_s2);
  }
  ASSERT_EQ(rows[0].size(), 6u);
  ASSERT_EQ(rows[1].size(), 6u);
  double largest = 0.0;
  for (const auto& r : rows[0]) largest = std::max(largest, r.force_W.norm());
  for (std::size_t p = 0; p < 6; ++p) EXPECT_LT((rows[0][p].force_W - rows[1][p].force_W).norm(), 1e-3 * largest) << p;
}

// Only a whole group in free flight is solved: a lone module has no latch, a body on the ground
// has ground forces the loads do not know.
TEST(LatchLoads, OnlyWholeGroupsInFreeFlightAreSolved) {
  {
    Simulation sim(hovering(0, scenario::Representation::Collapsed));
    LatchLoads loads(sim.scenario());
    step_to_record(sim);
    loads.compute(sim);
    EXPECT_TRUE(loads.rows().empty());
    ASSERT_EQ(loads.member_forces_N().size(), 24u);
    for (const float f : loads.member_forces_N()) EXPECT_TRUE(std::isnan(f));
  }
  {
    scenario::Scenario s = hovering(1, scenario::Representation::Collapsed);
    testing::rotors_off(s);
    s.initial[0].on_ground = true;
    s.initial[0].position_m = {0.0, 0.0, resting_centre_height_m(s.module, 1, s.initial[0].rpy_deg)};
    Simulation sim(s);
    LatchLoads loads(sim.scenario());
    for (int k = 0; k < 3; ++k) {
      step_to_record(sim);
      loads.compute(sim);
      EXPECT_TRUE(loads.rows().empty()) << "resting on the ground";
    }
  }
  {
    Simulation sim(hovering(1, scenario::Representation::Collapsed));
    LatchLoads loads(sim.scenario());
    loads.compute(sim);
    EXPECT_TRUE(loads.rows().empty()) << "no step taken yet";
    step_to_record(sim);
    loads.compute(sim);
    EXPECT_EQ(loads.rows().size(), 6u);
    for (const float f : loads.member_forces_N()) EXPECT_TRUE(std::isfinite(f));
  }
}

TEST(LatchLoads, TheFlightIsTheSameWithOrWithoutThem) {
  scenario::Scenario with = hovering(1, scenario::Representation::Links);
  scenario::Waypoint w0, w1;
  w0.position_m = {0.0, 0.0, 3.0};
  w1.t_s = 0.2;
  w1.position_m = {0.4, 0.0, 3.2};
  with.initial[0].waypoints = {w0, w1};
  scenario::Scenario without = with;
  without.outputs.latch_loads = false;
  Simulation a(with), b(without);
  LatchLoads loads(a.scenario());
  while (a.time_s() < 1.0) {
    a.step();
    b.step();
    if (a.record_due()) loads.compute(a);
  }
  EXPECT_GT(loads.solves(), 10);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

}  // namespace
}  // namespace ftasim::engine
