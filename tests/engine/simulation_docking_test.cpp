// Tests of docking in engine/simulation: capture, latch and merge in flight, momentum and poses across merges, failure cases.
#include "engine/event_json.h"
#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

namespace ftasim::engine {
namespace {

// Slots of a level-1 target whose module 0 holds `module0_W`: module i's centre, and its
// stand-off point `standoff_m` out along its slot direction p_{i+1}. From the lattice, not from
// the engine's docking code.
struct Slots {
  std::vector<Eigen::Vector3d> slot_W, standoff_W, axis;
};

Slots level1_slots(const scenario::Scenario& s, const Eigen::Vector3d& module0_W, double standoff_m) {
  const double unit_m = assembly::module_geometry(s.module).submodule_circumradius_m;
  const Eigen::Vector3d c0 = assembly::module_centre_lattice(assembly::ModuleId{0}, 1).position(unit_m);
  Slots out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ci = assembly::module_centre_lattice(assembly::ModuleId{i}, 1).position(unit_m);
    const Eigen::Vector3d axis = ci.normalized();  // p_{i+1}: the module centres sit along them
    out.axis.push_back(axis);
    out.slot_W.push_back(module0_W + ci - c0);
    out.standoff_W.push_back(module0_W + ci - c0 + standoff_m * axis);
  }
  return out;
}

std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Module 0 holds at (0, 0, 1.5); modules 1.. `arrivals` fly in from their stand-off points along
// a linear path of `approach_s` (0.5 m), one after another 7 s apart; the others wait at their
// stand-off points.
scenario::Scenario level1_docking(int arrivals, double approach_s = 5.0) {
  scenario::Scenario s;
  s.assembly.level = 1;
  const Eigen::Vector3d home(0, 0, 1.5);
  const Slots slots = level1_slots(s, home, 0.5);
  for (int i = 0; i < 4; ++i) {
    scenario::InitialBody b;
    b.level = 0;
    b.first_module = i;
    b.position_m = arr(i == 0 ? home : slots.standoff_W[static_cast<std::size_t>(i)]);
    if (i > 0 && i <= arrivals) {
      b.path = scenario::Path::Linear;
      const double start = 1.0 + 7.0 * (i - 1);
      b.waypoints = {scenario::Waypoint{start, b.position_m, 0.0, {}},
                     scenario::Waypoint{start + approach_s, arr(slots.slot_W[static_cast<std::size_t>(i)]), 0.0, {}}};
    }
    s.initial.push_back(b);
  }
  s.sim.duration_s = 1.0 + 7.0 * arrivals + 4.0;
  return s;
}

std::vector<nlohmann::json> events_of(Simulation& sim, const std::string& type, std::vector<nlohmann::json>& all) {
  for (const Event& e : sim.take_events()) all.push_back(nlohmann::json::parse(event_json(e)));
  std::vector<nlohmann::json> out;
  for (const auto& e : all)
    if (e["type"] == type) out.push_back(e);
  return out;
}

std::vector<std::string> types(const std::vector<nlohmann::json>& events) {
  std::vector<std::string> out;
  for (const auto& e : events)
    if (e["type"] != "waypoint" && e["type"] != "start" && e["type"] != "end") out.push_back(e["type"]);
  return out;
}

double rel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

Eigen::Vector3d vec(const nlohmann::json& j) { return Eigen::Vector3d(j[0], j[1], j[2]); }

TEST(SimulationDocking, FourTetracoptersBecomeAHoveringOneAssembly) {
  Simulation sim(level1_docking(3));
  std::vector<nlohmann::json> all;
  std::vector<double> before(7 * 4), after(7 * 4);
  std::vector<std::uint16_t> body_of(4);
  int merges_seen = 0;
  while (!sim.finished()) {
    sim.module_poses(before, body_of);
    sim.step();
    if (sim.merges() == merges_seen) continue;
    merges_seen = sim.merges();
    // Each module's pose is continuous across the merge, up to the latch's correction (and one
    // step of flight at under 0.15 m/s).
    sim.module_poses(after, body_of);
    const auto merges = events_of(sim, "merge", all);
    ASSERT_EQ(static_cast<int>(merges.size()), merges_seen);
    const nlohmann::json& m = merges.back();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p0(before[7 * i], before[7 * i + 1], before[7 * i + 2]);
      const Eigen::Vector3d p1(after[7 * i], after[7 * i + 1], after[7 * i + 2]);
      EXPECT_LE((p1 - p0).norm(), m["correction_m"].get<double>() + 0.15 * sim.dt_s() + 1e-9) << "module " << i;
    }
    // Momentum from Bullet's states just before and (read back from the new body) just after.
    EXPECT_LT(rel(vec(m["linear_momentum_after"]), vec(m["linear_momentum_before"])), 1e-9);
    EXPECT_LT(rel(vec(m["angular_momentum_after"]), vec(m["angular_momentum_before"])), 1e-9);
    EXPECT_EQ(m["ports"].size(), static_cast<std::size_t>(merges_seen)) << "the k-th arrival closes k ports";
  }
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  events_of(sim, "", all);
  EXPECT_EQ(types(all), (std::vector<std::string>{"capture", "latch", "merge", "capture", "latch", "merge", "capture",
                                                  "latch", "merge"}));
  EXPECT_EQ(sim.merges(), 3);
  EXPECT_EQ(sim.captures_failed(), 0);
  EXPECT_EQ(sim.retries(), 0);
  EXPECT_EQ(sim.collisions(), 0);  // the arrivals touch their slots only: docking, not collisions
  ASSERT_TRUE(sim.assembled());
  // The assembly time is the last merge's.
  ASSERT_TRUE(sim.assembled_at_s().has_value());
  EXPECT_EQ(*sim.assembled_at_s(), events_of(sim, "merge", all).back()["t"].get<double>());
  const Simulation::SlotErrors slots = sim.slot_errors();
  EXPECT_EQ(slots.modules_in_slot, 4);
  EXPECT_LT(slots.max_error_m, 1e-9);  // one rigid body: the latches made the geometry exact
  EXPECT_LT(sim.position_error_m(), 0.01);
  EXPECT_LT(sim.max_tilt_deg(), 5.0);
  // Bullet's own mass properties of the merged body are the 1-assembly's.
  const BulletMassReadback r = sim.world().readback(sim.body(0).world_index);
  const assembly::MassProperties expected = assembly::assembly_mass(sim.scenario().module, 1).total;
  EXPECT_NEAR(r.mass_kg, expected.mass_kg, 1e-9 * expected.mass_kg);
  const Eigen::Matrix3d R = sim.body_state(0).q_WB.toRotationMatrix();
  EXPECT_LT((r.inertia_W_kgm2 - R * expected.inertia_kgm2 * R.transpose()).norm(), 1e-9 * expected.inertia_kgm2.norm());
  // The merged body flies on all sixteen rotors.
  EXPECT_EQ(sim.body(0).rotor_count(), 16u);
}

// A target that starts whole is assembled at t = 0; one that never forms has no assembly time.
TEST(SimulationDocking, AnAssemblyThatStartsWholeIsAssembledAtTimeZero) {
  scenario::Scenario whole;
  whole.assembly.level = 1;
  whole.initial = {scenario::InitialBody{}};
  whole.initial[0].level = 1;
  whole.sim.duration_s = 0.1;
  Simulation sim(whole);
  ASSERT_TRUE(sim.assembled_at_s().has_value());
  EXPECT_EQ(*sim.assembled_at_s(), 0.0);
  Simulation apart(level1_docking(0));
  EXPECT_FALSE(apart.assembled_at_s().has_value());
}

TEST(SimulationDocking, BodyIdsNameOnlyBodiesFlyingNow) {
  Simulation sim(level1_docking(3));
  for (int b = 0; b < 4; ++b) EXPECT_EQ(sim.index_of(engine::BodyId{b}), b);
  while (!sim.finished() && sim.merges() == 0) sim.step();
  ASSERT_EQ(sim.merges(), 1);
  // The merge made body 4 and ended two bodies: their ids name nothing any more.
  const engine::BodyId merged{4};
  EXPECT_EQ(sim.body(merged).id, merged);
  EXPECT_EQ(sim.body(merged).rotor_count(), 8u);
  const auto& log = sim.merge_log();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].merged, 4u);
  const engine::BodyId gone{static_cast<std::int32_t>(log[0].arriving)};
  EXPECT_DEATH(sim.index_of(gone), "broken invariant: a BodyId names a body flying now");
  EXPECT_DEATH(sim.body_state(engine::BodyId{5}), "broken invariant: a BodyId names a body flying now");
  EXPECT_DEATH(sim.world().state(99), "broken invariant: a world body index names a body in the world");
  EXPECT_DEATH(sim.world().pull_wrench(engine::PullId{99}), "broken invariant: a PullId names a pull in the world");
}

TEST(SimulationDocking, TheMergedControllerTakesOverWithoutAStepInThrust) {
  // The commanded thrust of all bodies together, just before each merge and after the merged
  // body's first control step: the new controller starts from the state, not from scratch, so
  // the total stays within 2 % of the weight (the rotors' lag then smooths what is left).
  Simulation sim(level1_docking(3));
  const auto total_cmd_N = [&] {
    double t = 0;
    for (int b = 0; b < sim.body_count(); ++b) t += sim.flight(b).wrench_cmd[0];
    return t;
  };
  const double weight_N = assembly::assembly_mass(sim.scenario().module, 1).total.mass_kg * 9.80665;
  int merges_seen = 0;
  while (!sim.finished()) {
    const double before = total_cmd_N();
    sim.step();
    if (sim.merges() == merges_seen) continue;
    merges_seen = sim.merges();
    for (int k = 0; k < 2; ++k) sim.step();  // the next control step (500 Hz of 1 kHz)
    EXPECT_LT(std::abs(total_cmd_N() - before), 0.02 * weight_N) << "merge " << merges_seen;
  }
  EXPECT_EQ(merges_seen, 3);
}

TEST(SimulationDocking, SameScenarioGivesIdenticalEventLogs) {
  const auto log = [] {
    Simulation sim(level1_docking(1));
    std::string out;
    while (!sim.finished()) {
      sim.step();
      for (const Event& e : sim.take_events()) out += event_json(e) + "\n";
    }
    return out;
  };
  const std::string a = log();
  EXPECT_NE(a.find("\"merge\""), std::string::npos);
  EXPECT_EQ(a, log());
}

TEST(SimulationDocking, TooFastAnApproachBouncesAndNeverLatches) {
  // The script aims 20 cm past the slot, 0.7 m in 1 s, then back out: the module runs into
  // module 0 at far over the 0.15 m/s capture limit, bounces, and leaves.
  scenario::Scenario s = level1_docking(1);
  const Slots slots = level1_slots(s, Eigen::Vector3d(0, 0, 1.5), 0.5);
  auto& w = s.initial[1].waypoints;
  w = {scenario::Waypoint{1.0, arr(slots.standoff_W[1]), 0.0, {}},
       scenario::Waypoint{2.0, arr(slots.slot_W[1] - 0.2 * slots.axis[1]), 0.0, {}},
       scenario::Waypoint{3.0, arr(slots.standoff_W[1]), 0.0, {}}};
  s.sim.duration_s = 6.0;
  Simulation sim(s);
  std::vector<nlohmann::json> all;
  bool touched = false;
  while (!sim.finished()) {
    sim.step();
    touched = touched || sim.world().touches(sim.body(0).world_index, sim.body(1).world_index);
  }
  events_of(sim, "", all);
  EXPECT_EQ(sim.merges(), 0);
  for (const auto& e : all) EXPECT_NE(e["type"], "latch") << e.dump();
  EXPECT_TRUE(touched) << "a free body collides: it must bounce, not pass through";
}

TEST(SimulationDocking, AMisalignedApproachIsNeverCaptured) {
  // The arriving module aims 5 cm beside its slot (more than the 3 cm lateral envelope).
  scenario::Scenario s = level1_docking(1);
  const Slots slots = level1_slots(s, Eigen::Vector3d(0, 0, 1.5), 0.5);
  const Eigen::Vector3d side = slots.axis[1].cross(Eigen::Vector3d::UnitZ()).normalized();
  for (auto& w : s.initial[1].waypoints) {
    const Eigen::Vector3d p = Eigen::Vector3d(w.position_m[0], w.position_m[1], w.position_m[2]) + 0.05 * side;
    w.position_m = arr(p);
  }
  Simulation sim(s);
  std::vector<nlohmann::json> all;
  while (!sim.finished()) sim.step();
  events_of(sim, "", all);
  EXPECT_EQ(types(all), std::vector<std::string>{});
  EXPECT_EQ(sim.merges(), 0);
}

TEST(SimulationDocking, ACaptureThatCannotCloseIsReleasedAndRetriedFromTheStandOff) {
  // A pull too weak to draw the module in (and a short timeout): capture, release on timeout,
  // back off to the stand-off, fly in again and be captured again.
  scenario::Scenario s = level1_docking(1);
  s.docking.pull_force_N = 1e-4;
  s.docking.capture_timeout_s = 0.5;
  // Stop short of the slot: the script holds the module 2 cm out, inside the capture envelope
  // but outside the latch gate, so only the pull could close the gap.
  const Slots slots = level1_slots(s, Eigen::Vector3d(0, 0, 1.5), 0.5);
  s.initial[1].waypoints.back().position_m = arr(slots.slot_W[1] + 0.02 * slots.axis[1]);
  s.sim.duration_s = 16.0;
  Simulation sim(s);
  std::vector<nlohmann::json> all;
  while (!sim.finished()) sim.step();
  events_of(sim, "", all);
  const std::vector<std::string> seq = types(all);
  ASSERT_GE(seq.size(), 4u);
  EXPECT_EQ((std::vector<std::string>(seq.begin(), seq.begin() + 4)),
            (std::vector<std::string>{"capture", "release", "backed_off", "capture"}));
  for (const auto& e : all) {
    if (e["type"] == "release") {
      EXPECT_EQ(e["why"], "timeout");
    }
  }
  EXPECT_EQ(sim.merges(), 0);
  EXPECT_GE(sim.captures_failed(), 1);
  // Each back-off is one approach flown again.
  EXPECT_GE(sim.retries(), 1);
  EXPECT_EQ(sim.retries(), static_cast<int>(std::count(seq.begin(), seq.end(), "backed_off")));
  EXPECT_FALSE(sim.assembled_at_s().has_value());
}

}  // namespace
}  // namespace ftasim::engine
