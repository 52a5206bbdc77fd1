// Tests of tools/plan and `ftasim plan`: a self-assembly scenario planned and flown to completion as predicted, planned.yaml flying to the same outputs, and the refusals.
#include "tools/plan/scenario_plan.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/initial_contacts.h"
#include "engine/simulation.h"
#include "planning/airspace.h"
#include "tests/tools/cli/run_ftasim.h"
#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::plan {
namespace {

namespace fs = std::filesystem;
using testing::run_ftasim;
using testing::scratch;
using testing::slurp;

const std::string kLevel1 = std::string(FTASIM_SOURCE_DIR) + "/scenarios/self_assembly_level1.yaml";

// A planned scenario flown to its end: when the merge of all `modules` came (-1: never), its
// status and how many bodies crashed.
struct Flown {
  double completed_s = -1.0;
  engine::RunStatus status = engine::RunStatus::Ok;
  int crashes = 0;
};
Flown fly(const scenario::Scenario& scripted, std::size_t modules) {
  engine::Simulation sim(scripted);
  Flown out;
  while (!sim.finished()) {
    sim.step();
    for (const engine::Event& e : sim.take_events()) {
      if (const auto* m = std::get_if<engine::event::Merge>(&e); m && m->modules.size() == modules) out.completed_s = m->t_s;
      out.crashes += std::holds_alternative<engine::event::Crashed>(e);
    }
  }
  out.status = sim.status();
  return out;
}

TEST(ScenarioPlan, TheLevelOneSelfAssemblyFliesToCompletionWhenPredicted) {
  const scenario::Scenario s = scenario::load_scenario(kLevel1);
  const PlannedScenario p = plan_scenario(s);
  ASSERT_TRUE(p.plan.planned) << p.plan.why;
  ASSERT_EQ(p.scripted.initial.size(), 4u);
  for (const scenario::InitialBody& b : p.scripted.initial) {
    EXPECT_FALSE(b.free_slot);
    EXPECT_EQ(b.path, scenario::Path::Spline);
  }
  EXPECT_FALSE(p.scripted.assembly.goal.has_value());
  const Flown flown = fly(p.scripted, 4);
  const double completed_s = flown.completed_s;
  EXPECT_EQ(flown.status, engine::RunStatus::Ok);
  EXPECT_EQ(flown.crashes, 0);
  ASSERT_GT(completed_s, 0.0) << "the target never formed";
  // Flown within 10 % of the plan's prediction.
  EXPECT_LT(std::abs(completed_s - p.plan.predicted_assembly_time_s), 0.1 * p.plan.predicted_assembly_time_s)
      << completed_s << " s flown, " << p.plan.predicted_assembly_time_s << " s predicted";
  // planned.yaml reads back as the same scripted scenario.
  scenario::Scenario again = scenario::parse_scenario(scenario::resolved_yaml(p.scripted), p.scripted.source);
  EXPECT_EQ(again, p.scripted);
}

TEST(PlanCommand, WritesThePlanAndAScenarioThatFliesToTheSameOutputs) {
  const fs::path d = scratch("plan_command");
  const auto planned = run_ftasim("plan scenarios/self_assembly_level1.yaml --out '" + (d / "plan").string() + "'");
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  const nlohmann::json plan = nlohmann::json::parse(slurp(d / "plan" / "plan.json"));
  EXPECT_TRUE(plan["planned"].get<bool>());
  EXPECT_EQ(plan["assignment"].size(), 4u);
  EXPECT_EQ(plan["schedule"].size(), 1u);
  EXPECT_GT(plan["predicted_assembly_time_s"].get<double>(), 5.0);
  for (const auto& f : plan["flights"]) EXPECT_FALSE(f["knots_t_x_y_z_yaw"].empty());
  const auto run = run_ftasim("run scenarios/self_assembly_level1.yaml --out '" + (d / "run").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto again = run_ftasim("run '" + (d / "plan" / "planned.yaml").string() + "' --out '" + (d / "again").string() + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* f : {"timeseries.csv", "events.jsonl", "replay.ftr"}) EXPECT_EQ(slurp(d / "run" / f), slurp(d / "again" / f)) << f;
  nlohmann::json a = nlohmann::json::parse(slurp(d / "run" / "summary.json")), b = nlohmann::json::parse(slurp(d / "again" / "summary.json"));
  a.erase("source");  // the file each was run from
  b.erase("source");
  // The self-assembly run adds what its plan said; the flown keys are the same.
  EXPECT_EQ(a["predicted_assembly_time_s"], plan["predicted_assembly_time_s"]);
  EXPECT_EQ(a["spares_used"], 0);
  EXPECT_FALSE(b.contains("predicted_assembly_time_s"));
  a.erase("predicted_assembly_time_s");
  a.erase("spares_used");
  EXPECT_EQ(a, b);
  EXPECT_TRUE(a["assembled"].get<bool>());
  EXPECT_EQ(a["collisions"], 0);
  EXPECT_GT(a["assembly_time_s"].get<double>(), 0.0);
  // The run keeps the plan with its outputs, the same the plan command wrote.
  EXPECT_EQ(slurp(d / "run" / "plan.json"), slurp(d / "plan" / "plan.json"));
  EXPECT_EQ(slurp(d / "run" / "planned.yaml"), slurp(d / "plan" / "planned.yaml"));
  // A scripted run into the same folder leaves no plan of the earlier run beside its outputs.
  ASSERT_EQ(run_ftasim("run scenarios/dock_level1.yaml --out '" + (d / "run").string() + "'").exit_code, 0);
  EXPECT_FALSE(fs::exists(d / "run" / "plan.json"));
  EXPECT_FALSE(fs::exists(d / "run" / "planned.yaml"));
}

TEST(PlanCommand, RefusesAScenarioWithoutAGoalAndSaysWhyThereIsNoPlan) {
  const fs::path d = scratch("plan_refusals");
  const auto no_goal = run_ftasim("plan scenarios/dock_level1.yaml --out '" + (d / "a").string() + "'");
  EXPECT_EQ(no_goal.exit_code, 2);
  EXPECT_EQ(no_goal.err,
            "ftasim plan: scenarios/dock_level1.yaml: assembly.goal: missing, so there is nothing to plan (a scenario with a "
            "goal lists modules the planner assembles there)\n");
  EXPECT_FALSE(fs::exists(d / "a"));
  // A goal so low that the target would touch the ground: no plan, no outputs, for both verbs.
  const fs::path low = d / "low.yaml";
  std::string text = slurp(kLevel1);
  text.replace(text.find("position_m: [0, 0, 2.5]"), 23, "position_m: [0, 0, 0.4]");
  std::ofstream(low) << text;
  for (const std::string verb : {"plan", "run"}) {
    const auto r = run_ftasim(verb + " '" + low.string() + "' --out '" + (d / verb).string() + "'");
    EXPECT_EQ(r.exit_code, 1) << verb;
    EXPECT_NE(r.err.find("no plan: module"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the goal is within the clearance of the ground or an obstacle"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / verb)) << verb;
  }
}

}  // namespace
}  // namespace ftasim::plan

namespace ftasim::plan {
namespace {

TEST(Scatter, DrawsItsModulesFromTheSeedApartInTheBoxAndRestingOnTheGround) {
  scenario::Scenario s = scenario::parse_scenario(
      "format: ftasim/1\nassembly: {level: 2, goal: {position_m: [0, 0, 3.5]}}\n"
      "scatter: {count: 18, box: {min_m: [-5, -4, 0], max_m: [5, 4, 0]}, min_separation_m: 1.2}\n",
      "s.yaml");
  const std::vector<scenario::InitialBody> a = scatter_modules(s);
  ASSERT_EQ(a.size(), 18u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].free_slot);
    EXPECT_TRUE(a[i].on_ground);
    EXPECT_GE(a[i].position_m[0], -5.0);
    EXPECT_LE(a[i].position_m[0], 5.0);
    EXPECT_GE(a[i].position_m[1], -4.0);
    EXPECT_LE(a[i].position_m[1], 4.0);
    EXPECT_EQ(a[i].position_m[2], engine::resting_centre_height_m(s.module, 0, a[i].rpy_deg));
    EXPECT_GE(a[i].rpy_deg[2], -180.0);
    EXPECT_LT(a[i].rpy_deg[2], 180.0);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE(std::hypot(a[i].position_m[0] - a[j].position_m[0], a[i].position_m[1] - a[j].position_m[1]), 1.2);
  }
  EXPECT_EQ(scatter_modules(s), a);  // the same seed, the same field
  s.sim.seed = 2;
  EXPECT_NE(scatter_modules(s), a);
  // Planned and scripted: 16 slots; the two spares left out get ids 16 and 17 in the order drawn
  // and stay where they rest; the scripted scenario reads back the same.
  const PlannedScenario p = plan_scenario(s);
  ASSERT_TRUE(p.plan.planned) << p.plan.why;
  const std::vector<scenario::InitialBody> drawn = scatter_modules(s);  // seed 2's
  std::vector<int> spares;
  for (std::size_t c = 0; c < p.scripted.initial.size(); ++c) {
    const scenario::InitialBody& b = p.scripted.initial[c];
    if (p.plan.slot_of_candidate[c] >= 0) {
      EXPECT_EQ(b.first_module, p.plan.slot_of_candidate[c]);
      continue;
    }
    spares.push_back(b.first_module);
    EXPECT_TRUE(b.waypoints.empty());
    EXPECT_EQ(b.position_m, drawn[c].position_m);
  }
  EXPECT_EQ(spares, (std::vector<int>{16, 17}));
  EXPECT_EQ(p.spares_used, 0);  // no module has a fault: none was replaced
  scenario::Scenario again = scenario::parse_scenario(scenario::resolved_yaml(p.scripted), p.scripted.source);
  EXPECT_EQ(again, p.scripted);
}

TEST(Scatter, AScatteredLevelTwoSelfAssemblyFliesToCompletion) {
  const scenario::Scenario s = scenario::parse_scenario(
      "format: ftasim/1\nassembly: {level: 2, goal: {position_m: [0, 0, 3.5]}}\n"
      "scatter: {box: {min_m: [-5, -5, 0], max_m: [5, 5, 0]}}\nsim: {duration_s: 40, seed: 3}\n",
      "s.yaml");
  const PlannedScenario p = plan_scenario(s);
  ASSERT_TRUE(p.plan.planned) << p.plan.why;
  const Flown flown = fly(p.scripted, 16);
  const double completed_s = flown.completed_s;
  EXPECT_EQ(flown.status, engine::RunStatus::Ok);
  EXPECT_EQ(flown.crashes, 0);
  ASSERT_GT(completed_s, 0.0) << "the target never formed";
  EXPECT_LT(completed_s, 40.0);
  EXPECT_LT(std::abs(completed_s - p.plan.predicted_assembly_time_s), 0.1 * p.plan.predicted_assembly_time_s);
}

}  // namespace
}  // namespace ftasim::plan

namespace ftasim::plan {
namespace {

TEST(ScenarioPlan, KnownFaultsGoWhereTheAssemblyKeepsItsMarginAndFlyFromTheStart) {
  const scenario::Scenario s = scenario::parse_scenario(
      "format: ftasim/1\nassembly: {level: 2, goal: {position_m: [0, 0, 3.5]}}\n"
      "scatter:\n  box: {min_m: [-5, -5, 0], max_m: [5, 5, 0]}\n"
      "  faulty: [{count: 2, faults: [{k: 3, mode: degraded, factor: 0.5}]}]\nsim: {duration_s: 45}\n",
      "f.yaml");
  const PlannedScenario p = plan_scenario(s);
  ASSERT_TRUE(p.plan.planned) << p.plan.why;
  // The two faulty modules (the first two drawn) in slots whose finished assembly keeps at least
  // a quarter of its healthy margin, as the fault-aware assignment promises.
  EXPECT_GE(p.plan.assignment.margin, 0.25 * p.plan.assignment.healthy_margin);
  // (Here the full healthy margin: two top rotors at half thrust, placed where no binding facet
  // of the finished assembly's zonotope needs them.)
  EXPECT_LE(p.plan.assignment.margin, p.plan.assignment.healthy_margin * (1 + 1e-12));
  EXPECT_GT(p.plan.assignment.placements, 1);
  // The scripted scenario carries them as faults of their slots' rotors from t = 0, known at once.
  ASSERT_EQ(p.scripted.faults.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const scenario::FaultSpec& f = p.scripted.faults[i];
    EXPECT_EQ(f.t_s, 0.0);
    EXPECT_EQ(f.pick, scenario::FaultPick::ModuleRotor);
    EXPECT_EQ(f.module, p.plan.slot_of_candidate[i]);
    EXPECT_EQ(f.k, 3);
    EXPECT_EQ(f.mode, scenario::FaultMode::Degraded);
    EXPECT_EQ(f.factor, 0.5);
    EXPECT_EQ(f.detection, scenario::FaultDetection::Immediate);
  }
  const Flown flown = fly(p.scripted, 16);
  EXPECT_EQ(flown.status, engine::RunStatus::Ok);
  EXPECT_EQ(flown.crashes, 0);
  EXPECT_GT(flown.completed_s, 0.0) << "the target never formed";
}

}  // namespace
}  // namespace ftasim::plan

namespace ftasim::plan {
namespace {

const std::string kObstacles = std::string(FTASIM_SOURCE_DIR) + "/scenarios/self_assembly_level2_obstacles.yaml";

// The nearest distance from segment a-b to an obstacle's surface, sampled every 1 cm.
double segment_clearance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::vector<scenario::Obstacle>& obstacles) {
  double nearest = 1e300;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / n);
    for (const scenario::Obstacle& o : obstacles) nearest = std::min(nearest, planning::obstacle_distance_m(o, p));
  }
  return nearest;
}

// The pillars stand across the way: at least half of the transfers, flown straight from where
// they start to where they end, would strike one (their body's bounding sphere would reach a
// pillar); the plan's flown curves keep the clearance from every pillar, and the flight
// assembles with no collision, every module in its slot.
// Seed 43's field has a final approach whose corridor another body crosses while it waits at its
// staging point: the approach waits for it to pass (it had no plan before it could).
TEST(ScenarioPlan, AmongPillarsTheTransfersGoRoundWhatTheStraightLineWouldStrike) {
  for (const std::uint64_t seed : {1u, 43u}) {
    SCOPED_TRACE(seed);
    scenario::Scenario s = scenario::load_scenario(kObstacles);
    s.sim.seed = seed;
    ASSERT_FALSE(s.obstacles.empty());
    const PlannedScenario p = plan_scenario(s);
    ASSERT_TRUE(p.plan.planned) << p.plan.why;
    int transfers = 0, struck = 0;
    for (const planning::PlannedFlight& f : p.plan.flights) {
      if (f.kind != planning::FlightKind::Transfer) continue;
      ++transfers;
      const double radius = planning::body_radius_m(s.module, f.level);
      if (segment_clearance_m(f.knots.front().head<3>(), f.knots.back().head<3>(), s.obstacles) < radius) ++struck;
      // The flown curve through the knots, sampled: never within the clearance of a pillar (the
      // planner's own check is every 0.05 s on the timed curve; the knots here bound it).
      for (std::size_t k = 0; k + 1 < f.knots.size(); ++k)
        EXPECT_GE(segment_clearance_m(f.knots[k].head<3>(), f.knots[k + 1].head<3>(), s.obstacles), radius)
            << "flight of body " << f.body << " knot " << k;
    }
    EXPECT_GE(2 * struck, transfers) << struck << " of " << transfers << " straight transfers would strike a pillar";
    engine::Simulation sim(p.scripted);
    while (!sim.finished()) sim.step();
    EXPECT_EQ(sim.status(), engine::RunStatus::Ok);
    EXPECT_EQ(sim.collisions(), 0);
    EXPECT_EQ(sim.bodies_crashed(), 0);
    ASSERT_TRUE(sim.assembled());
    EXPECT_EQ(sim.slot_errors().modules_in_slot, 16);
    ASSERT_TRUE(sim.assembled_at_s().has_value());
    EXPECT_LT(std::abs(*sim.assembled_at_s() - p.plan.predicted_assembly_time_s), 0.1 * p.plan.predicted_assembly_time_s)
        << *sim.assembled_at_s() << " s flown, " << p.plan.predicted_assembly_time_s << " s predicted";
  }
}

}  // namespace
}  // namespace ftasim::plan

namespace ftasim::plan {
namespace {

// The faults scenario lists one module more than the target: the plan leaves one out (a faulty
// one: spares_used 1), which stays resting where it was while the other sixteen assemble; its
// known fault goes with it, on its own rotors (module 16's); the target counts its sixteen.
TEST(ScenarioPlan, ASpareStaysWhereItRestsWhileTheOthersAssemble) {
  const scenario::Scenario s =
      scenario::load_scenario(std::string(FTASIM_SOURCE_DIR) + "/scenarios/self_assembly_level2_faults.yaml");
  const PlannedScenario p = plan_scenario(s);
  ASSERT_TRUE(p.plan.planned) << p.plan.why;
  ASSERT_EQ(p.scripted.initial.size(), 17u);
  std::size_t spare = 17;
  for (std::size_t c = 0; c < 17; ++c)
    if (p.scripted.initial[c].first_module == 16) spare = c;
  ASSERT_LT(spare, 17u);
  EXPECT_LT(p.plan.slot_of_candidate[spare], 0);
  EXPECT_EQ(p.spares_used, 1);
  EXPECT_LT(spare, 2u) << "the spare is one of the two faulty modules (drawn first)";
  int on_spare = 0;
  for (const scenario::FaultSpec& f : p.scripted.faults) on_spare += f.module == 16 ? 1 : 0;
  EXPECT_EQ(on_spare, 1);
  engine::Simulation sim(p.scripted);
  const Eigen::Vector3d start = sim.body_state(static_cast<int>(spare)).com_W;
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.status(), engine::RunStatus::Ok);
  EXPECT_EQ(sim.collisions(), 0);
  ASSERT_TRUE(sim.assembled());
  EXPECT_EQ(sim.body_count(), 2);
  EXPECT_EQ(sim.slot_errors().modules_in_slot, 16);
  EXPECT_EQ(sim.bodies_landed(), 1);
  // The spare, a body of its own to the end, never left the ground.
  for (int b = 0; b < sim.body_count(); ++b)
    if (sim.body(b).model.modules.size() == 1) {
      EXPECT_EQ(sim.body(b).model.modules[0].value, 16);
      EXPECT_LT((sim.body_state(b).com_W - start).norm(), 0.01);
    }
}

}  // namespace
}  // namespace ftasim::plan
