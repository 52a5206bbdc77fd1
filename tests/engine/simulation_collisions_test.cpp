// Tests of collisions in engine/simulation: a flying body that strikes an obstacle crashes, two bodies not meant to dock that touch are a collision.
#include "engine/event_json.h"
#include "engine/simulation.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "engine/body_runtime.h"
#include "engine/bullet/physics_world.h"
#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

using testing::of_type;

scenario::InitialBody module_flying(int module, std::array<double, 3> from, std::array<double, 3> to, double start_s, double arrive_s) {
  scenario::InitialBody b;
  b.level = 0;
  b.first_module = module;
  b.position_m = from;
  b.path = scenario::Path::Smooth;
  b.waypoints = {scenario::Waypoint{start_s, from, 0.0, {}}, scenario::Waypoint{arrive_s, to, 0.0, {}}};
  return b;
}

std::vector<Event> run(Simulation& sim) {
  std::vector<Event> all;
  while (!sim.finished()) {
    sim.step();
    for (Event& e : sim.take_events()) all.push_back(std::move(e));
  }
  return all;
}

// A module flown through a pillar meets it (a collision with obstacle 1 of two) and crashes there.
TEST(SimulationCollisions, AModuleFlownIntoAPillarCrashesAgainstIt) {
  scenario::Scenario s;
  s.assembly.level = 1;
  s.initial = {module_flying(0, {0, 0, 2}, {4, 0, 2}, 0.5, 4.5)};
  scenario::Obstacle far, pillar;
  far.shape = pillar.shape = scenario::ObstacleShape::Cylinder;
  far.centre_m = {-5, -5, 2};
  pillar.centre_m = {2, 0, 2.5};
  pillar.radius_m = 0.3;
  pillar.height_m = 5.0;
  s.obstacles = {far, pillar};
  s.sim.duration_s = 6.0;
  Simulation sim(s);
  const std::vector<Event> events = run(sim);
  const auto hits = of_type<event::Collision>(events);
  const auto crashes = of_type<event::Crashed>(events);
  ASSERT_EQ(hits.size(), 1u);
  ASSERT_EQ(crashes.size(), 1u);
  EXPECT_EQ(hits[0].obstacle, 1);
  EXPECT_EQ(hits[0].body, crashes[0].body);
  EXPECT_EQ(hits[0].t_s, crashes[0].t_s);
  EXPECT_GT(hits[0].speed_m_s, 0.3);  // mid-transfer: about the path's 1 m/s
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_EQ(sim.status(), RunStatus::Crashed);
  // Where it struck: its centre within its size of the pillar's surface, on the near side.
  const double x = sim.body_state(0).com_W.x();
  EXPECT_LT(x, 2.0 - 0.3);
  EXPECT_GT(x, 2.0 - 0.3 - 0.5);
  EXPECT_EQ(event_json(Event{hits[0]}).find(R"("type":"collision")"), 1u);
  // Without the pillar the same flight is clean.
  s.obstacles = {far};
  Simulation clear(s);
  const std::vector<Event> clean = run(clear);
  EXPECT_TRUE(of_type<event::Collision>(clean).empty());
  EXPECT_EQ(clear.status(), RunStatus::Ok);
}

// Two modules of different 1-assemblies of a 2-assembly (no port joins them: they are not meant
// to dock) flown head on into each other: one collision, whatever the bodies do after it.
TEST(SimulationCollisions, TwoModulesNotMeantForDockingCollide) {
  scenario::Scenario s;
  s.assembly.level = 2;
  s.initial = {module_flying(0, {-1.5, 0, 2}, {1.5, 0, 2}, 0.5, 4.5), module_flying(4, {1.5, 0, 2}, {-1.5, 0, 2}, 0.5, 4.5)};
  s.sim.duration_s = 4.0;
  Simulation sim(s);
  const std::vector<Event> events = run(sim);
  const auto hits = of_type<event::Collision>(events);
  ASSERT_GE(hits.size(), 1u);
  EXPECT_EQ(hits[0].body.value, 0u);
  EXPECT_EQ(hits[0].other.value, 1u);
  EXPECT_EQ(hits[0].obstacle, -1);
  EXPECT_GT(hits[0].speed_m_s, 0.5);  // closing at about twice the paths' mean speed
  EXPECT_EQ(sim.collisions(), static_cast<int>(hits.size()));
  EXPECT_EQ(event_json(Event{hits[0]}).find(R"("bodies":[0,1])") != std::string::npos, true);
  // One of them a metre and a half higher: they pass.
  s.initial[1] = module_flying(4, {1.5, 0, 3.5}, {-1.5, 0, 3.5}, 0.5, 4.5);
  Simulation apart(s);
  EXPECT_TRUE(of_type<event::Collision>(run(apart)).empty());
  EXPECT_EQ(apart.collisions(), 0);
}

// Where module `other` touches `module0` when it hovers beside it along -y: the offset at which
// their solids are 4.5 mm apart, their colliders (each grown by its 2 mm margin) 0.5 mm: in
// contact, not pushed apart; found by bisection on Bullet's own penetration depth.
std::array<double, 3> touching_beside(const scenario::Scenario& s, const std::array<double, 3>& module0, int other) {
  scenario::InitialBody a, b;
  a.first_module = 0;
  a.position_m = module0;
  b.first_module = other;
  const BodyModel ma = compile_body(s, a), mb = compile_body(s, b);
  double lo = 0.0, hi = 2.0;  // overlapping, apart
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    PhysicsWorld w(1e-3);
    b.position_m = {module0[0], module0[1] - mid, module0[2]};
    w.add_body(ma, initial_state(ma, a));
    w.add_body(mb, initial_state(mb, b));
    const std::vector<BodyPenetration> p = w.body_penetrations();
    (p.empty() || p[0].depth_m < -0.0045 ? hi : lo) = mid;
  }
  return {module0[0], module0[1] - hi, module0[2]};
}

// Bodies may start touching: module 4 hovers against module 0 from the start (no latch pair
// joins them in a 2-assembly's target), which is no collision; nor is it one when module 1
// docks onto module 0 and module 4 touches the merged body.
TEST(SimulationCollisions, BodiesThatStartTouchingOrMergeBesideOneAnotherDoNotCollide) {
  scenario::Scenario s;
  s.assembly.level = 2;
  const std::array<double, 3> home = {0, 0, 1.5};
  const double unit_m = assembly::module_geometry(s.module).submodule_circumradius_m;
  const Eigen::Vector3d c0 = assembly::module_centre_lattice(assembly::ModuleId{0}, 2).position(unit_m);
  const Eigen::Vector3d c1 = assembly::module_centre_lattice(assembly::ModuleId{1}, 2).position(unit_m);
  const Eigen::Vector3d slot = Eigen::Vector3d(home[0], home[1], home[2]) + c1 - c0;
  const Eigen::Vector3d axis = (c1 - assembly::group_centre_lattice(1, 0, 2).position(unit_m)).normalized();
  const Eigen::Vector3d standoff = slot + 0.5 * axis;
  scenario::InitialBody m0, m1, m4;
  m0.first_module = 0;
  m0.position_m = home;
  m1 = module_flying(1, {standoff.x(), standoff.y(), standoff.z()}, {slot.x(), slot.y(), slot.z()}, 1.0, 6.0);
  m4.first_module = 4;
  m4.position_m = touching_beside(s, home, 4);
  s.initial = {m0, m1, m4};
  s.sim.duration_s = 9.0;
  Simulation sim(s);
  sim.step();
  ASSERT_FALSE(sim.world().touching_pairs().empty()) << "module 4 starts against module 0";
  const std::vector<Event> events = run(sim);
  ASSERT_EQ(sim.merges(), 1);
  for (const auto& c : of_type<event::Collision>(events)) ADD_FAILURE() << event_json(Event{c});
  EXPECT_TRUE(of_type<event::Collision>(events).empty());
  EXPECT_EQ(sim.collisions(), 0);
}

}  // namespace
}  // namespace ftasim::engine
