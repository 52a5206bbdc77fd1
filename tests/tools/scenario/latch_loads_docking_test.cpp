// Latch loads through docking (dock_level2.yaml recorded at every step): a merge in a record step leaves every other solved body's loads in place, a body a capture pulls is not solved, and a new body's ports are numbered as the target's.
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "engine/latch_loads.h"
#include "engine/simulation.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

std::set<std::int32_t> solved_bodies(const engine::LatchLoads& loads) {
  std::set<std::int32_t> ids;
  for (const engine::LatchLoadRow& r : loads.rows()) ids.insert(r.body.value);
  return ids;
}

TEST(LatchLoadsDocking, MergesKeepTheOtherBodiesLoadsAndPulledBodiesHaveNone) {
  Scenario s = load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / "dock_level2.yaml").string());
  s.sim.record_rate_hz = s.sim.physics_rate_hz;  // every step a record
  s.outputs.latch_loads = true;
  engine::Simulation sim(s);
  engine::LatchLoads loads(sim.scenario());
  const std::vector<assembly::Port> target = assembly::assembly_ports(s.assembly.level);
  std::set<std::int32_t> before;
  int merge_steps_checked = 0;
  int pulled_steps = 0;
  while (!sim.finished()) {
    const int merges = sim.merges();
    // The bodies a capture pulls during this step (captured as it begins): no loads for them.
    std::set<std::int32_t> pulled;
    for (std::size_t k = 0; k < sim.model().pairs.size(); ++k)
      if (sim.state().pairs[k].latch.state() == engine::LatchState::Captured)
        for (const int b : {sim.model().pairs[k].body_a, sim.model().pairs[k].body_b}) pulled.insert(sim.body_id(b).value);
    sim.step();
    loads.compute(sim);
    const std::set<std::int32_t> now = solved_bodies(loads);
    for (const std::int32_t id : pulled) EXPECT_FALSE(now.count(id)) << "body " << id << " solved while a capture pulled it";
    pulled_steps += pulled.empty() ? 0 : 1;
    for (const engine::LatchLoadRow& r : loads.rows()) {
      // The port is the target's, joining the row's modules.
      ASSERT_GE(r.port, 0);
      ASSERT_LT(r.port, static_cast<int>(target.size()));
      EXPECT_EQ(target[static_cast<std::size_t>(r.port)].module_a.value, r.module_a);
      EXPECT_EQ(target[static_cast<std::size_t>(r.port)].module_b.value, r.module_b);
    }
    if (sim.merges() > merges) {
      // Every body solved the step before that still flies (not one of the merged two) is solved now.
      std::set<std::int32_t> alive;
      for (int b = 0; b < sim.body_count(); ++b) alive.insert(sim.body_id(b).value);
      int kept = 0;
      for (const std::int32_t id : before)
        if (alive.count(id)) {
          EXPECT_TRUE(now.count(id)) << "body " << id << " lost its loads at the merge at t = " << sim.time_s() << " s";
          ++kept;
        }
      if (kept > 0) ++merge_steps_checked;
    }
    before = now;
  }
  EXPECT_GE(merge_steps_checked, 1) << "no merge happened beside a solved body";
  EXPECT_GT(pulled_steps, 100) << "no capture pulled a body";
  EXPECT_GT(loads.solves(), 1000);
  EXPECT_LT(loads.max_residual_N(), 1e-6);
}

}  // namespace
}  // namespace ftasim::scenario
