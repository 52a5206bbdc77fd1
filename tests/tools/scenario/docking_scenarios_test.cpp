// The docking scenario files fly to their ends: every module in its slot, hovering, the merges' momenta kept.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "assembly/assembly_mass.h"
#include "engine/event_json.h"
#include "engine/body_runtime.h"
#include "engine/simulation.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

struct Flown {
  int merges = 0;
  int merge_events = 0;
  double worst_linear_rel = 0, worst_angular_rel = 0;
};

Flown fly(engine::Simulation& sim) {
  Flown f;
  const auto v = [](const nlohmann::json& j) { return Eigen::Vector3d(j[0], j[1], j[2]); };
  while (!sim.finished()) {
    sim.step();
    for (const engine::Event& ev : sim.take_events()) {
      const nlohmann::json e = nlohmann::json::parse(engine::event_json(ev));
      if (e["type"] != "merge") continue;
      ++f.merge_events;
      const Eigen::Vector3d l0 = v(e["linear_momentum_before"]), l1 = v(e["linear_momentum_after"]);
      const Eigen::Vector3d h0 = v(e["angular_momentum_before"]), h1 = v(e["angular_momentum_after"]);
      f.worst_linear_rel = std::max(f.worst_linear_rel, (l1 - l0).norm() / l0.norm());
      f.worst_angular_rel = std::max(f.worst_angular_rel, (h1 - h0).norm() / h0.norm());
    }
  }
  f.merges = sim.merges();
  return f;
}

void expect_assembled_and_hovering(const std::string& file, int level,
                                   Representation representation = Representation::Collapsed) {
  SCOPED_TRACE(file);
  Scenario scenario = load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / file).string());
  scenario.assembly.representation = representation;
  engine::Simulation sim(scenario);
  const Flown f = fly(sim);
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  const int modules = 1 << (2 * level);
  EXPECT_EQ(f.merges, modules - 1);  // one body from `modules` free ones
  EXPECT_EQ(f.merge_events, f.merges);
  EXPECT_EQ(sim.captures_failed(), 0);
  EXPECT_LT(f.worst_linear_rel, 1e-9);
  EXPECT_LT(f.worst_angular_rel, 1e-9);
  ASSERT_TRUE(sim.assembled());
  const engine::Simulation::SlotErrors slots = sim.slot_errors();
  EXPECT_EQ(slots.modules_in_slot, modules);
  // Hovering where it should: within 1 cm of its reference, level within 1 deg, at rest.
  EXPECT_LT(sim.position_error_m(), 0.01);
  const engine::BodyState s = sim.body_state(0);
  EXPECT_LT(engine::tilt_deg(s.q_WB), 1.0);
  EXPECT_LT(s.velocity_W.norm(), 0.01);
  // Bullet's own mass properties of the result are the n-assembly's.
  const engine::BulletMassReadback r = sim.world().readback(sim.body(0).world_index);
  const assembly::MassProperties expected = assembly::assembly_mass(sim.scenario().module, level).total;
  EXPECT_NEAR(r.mass_kg, expected.mass_kg, 1e-9 * expected.mass_kg);
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  EXPECT_LT((r.inertia_W_kgm2 - R * expected.inertia_kgm2 * R.transpose()).norm(), 1e-9 * expected.inertia_kgm2.norm());
}

TEST(DockingScenarios, DockLevel1EndsAsAHoveringOneAssembly) { expect_assembled_and_hovering("dock_level1.yaml", 1); }

TEST(DockingScenarios, DockLevel2EndsAsAHoveringTwoAssembly) { expect_assembled_and_hovering("dock_level2.yaml", 2); }

// The same flights with every body a multibody of fixed links (merges build multibodies).
TEST(DockingScenarios, DockLevel1AsLinks) { expect_assembled_and_hovering("dock_level1.yaml", 1, Representation::Links); }
TEST(DockingScenarios, DockLevel2AsLinks) { expect_assembled_and_hovering("dock_level2.yaml", 2, Representation::Links); }

TEST(DockingScenarios, DockPairLatchesOnePort) {
  engine::Simulation sim(load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / "dock_pair.yaml").string()));
  const Flown f = fly(sim);
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  EXPECT_EQ(f.merges, 1);
  EXPECT_LT(f.worst_linear_rel, 1e-9);
  EXPECT_LT(f.worst_angular_rel, 1e-9);
  EXPECT_FALSE(sim.assembled());  // two of the four modules
  EXPECT_EQ(sim.body_count(), 3);
  EXPECT_EQ(sim.body(0).model.modules.size(), 2u);
  EXPECT_EQ(sim.slot_errors().modules_in_slot, 2);  // the pair; the others wait 0.5 m out
}

// A failed capture, a back-off and a retry that latches, in this order and nothing else.
TEST(DockingScenarios, DockRetryFailsOnceThenLatches) {
  engine::Simulation sim(load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / "dock_retry.yaml").string()));
  std::vector<std::string> sequence;
  while (!sim.finished()) {
    sim.step();
    for (const engine::Event& ev : sim.take_events()) {
      const nlohmann::json e = nlohmann::json::parse(engine::event_json(ev));
      if (e["type"] == "release") {
        EXPECT_EQ(e["why"], "timeout");
      }
      if (e["type"] != "waypoint" && e["type"] != "start" && e["type"] != "end") sequence.push_back(e["type"]);
    }
  }
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  EXPECT_EQ(sequence, (std::vector<std::string>{"capture", "release", "backed_off", "capture", "latch", "merge"}));
  EXPECT_EQ(sim.captures_failed(), 1);
  EXPECT_EQ(sim.merges(), 1);
}

}  // namespace
}  // namespace ftasim::scenario
