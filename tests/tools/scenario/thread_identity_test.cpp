// The determinism contract across thread counts: the same scenario on 1, 2 and 3 threads has the same state hash every simulated second and the same events.
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/event_json.h"
#include "engine/simulation.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

Scenario from_file(const std::string& name) {
  return load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / name).string());
}

// 256 free Tetracopters (a level-4 target) hovering on a grid: enough bodies that every
// per-body stage splits into tasks.
Scenario free_fleet(double seconds) {
  Scenario s;
  s.name = "free-256";
  s.assembly.level = 4;
  for (int i = 0; i < 256; ++i) {
    InitialBody b;
    b.first_module = i;
    b.position_m = {1.5 * (i % 16), 1.5 * (i / 16), 10.0};
    s.initial.push_back(b);
  }
  s.sim.duration_s = seconds;
  return s;
}

// kShardMinBodies free Tetracopters (Bullet's step in two shards of its own, stepped in
// parallel), two of which fly into each other across the line between the shards.
Scenario sharded_fleet(double seconds) {
  Scenario s;
  s.name = "free-512-head-on";
  s.assembly.level = 5;
  const auto at = [](int i) { return std::array<double, 3>{1.5 * (i % 16), 1.5 * (i / 16), 10.0}; };
  for (int i = 0; i < engine::kShardMinBodies; ++i) {
    InitialBody b;
    b.first_module = i;
    b.position_m = at(i);
    s.initial.push_back(b);
  }
  // Row 15 and row 16 of column 3 (the split is across the rows), each to the point between them.
  for (const int i : {15 * 16 + 3, 16 * 16 + 3}) {
    InitialBody& b = s.initial[static_cast<std::size_t>(i)];
    b.path = Path::Linear;
    b.waypoints = {Waypoint{0.0, b.position_m, 0.0, {}}, Waypoint{0.4, {1.5 * 3, 1.5 * 15.5, 10.0}, 0.0, {}}};
  }
  s.sim.duration_s = seconds;
  return s;
}

struct Trace {
  std::vector<std::uint64_t> hashes;  // at every whole simulated second, and at the end
  std::string events;
  engine::StageProfile profile;
};

Trace fly(const Scenario& s, int threads) {
  engine::Simulation sim(s, threads);
  EXPECT_EQ(sim.threads(), threads);
  Trace t;
  const std::int64_t per_second = std::llround(s.sim.physics_rate_hz);
  while (!sim.finished()) {
    sim.step();
    if (sim.steps() % per_second == 0) t.hashes.push_back(sim.state_hash());
    for (const engine::Event& e : sim.take_events()) t.events += engine::event_json(e) + "\n";
  }
  t.hashes.push_back(sim.state_hash());
  t.profile = sim.profile();
  return t;
}

void expect_identical_for_any_thread_count(const Scenario& s) {
  SCOPED_TRACE(s.name);
  const Trace one = fly(s, 1);
  ASSERT_GE(one.hashes.size(), 2u);
  for (const int threads : {2, 3}) {
    const Trace many = fly(s, threads);
    ASSERT_EQ(many.hashes.size(), one.hashes.size()) << threads << " threads";
    for (std::size_t k = 0; k < one.hashes.size(); ++k)
      ASSERT_EQ(many.hashes[k], one.hashes[k]) << threads << " threads, at second " << k + 1;
    EXPECT_EQ(many.events, one.events) << threads << " threads";
  }
}

TEST(ThreadIdentity, DockLevel2IsTheSameOnOneTwoAndThreeThreads) {
  // Sixteen bodies docking: captures, pulls, fifteen merges (each a recompile of the work layout).
  expect_identical_for_any_thread_count(from_file("dock_level2.yaml"));
}

TEST(ThreadIdentity, Level5HoverIsTheSameOnOneTwoAndThreeThreads) {
  // One body of 4096 rotors: its rotor loop is four blocks of 1024 that run on different threads.
  expect_identical_for_any_thread_count(from_file("hover_level5.yaml"));
}

TEST(ThreadIdentity, ManyFreeBodiesAreTheSameOnOneTwoAndThreeThreads) {
  expect_identical_for_any_thread_count(free_fleet(2.0));
}

TEST(ThreadIdentity, BodiesInShardsAreTheSameOnOneTwoAndThreeThreads) {
  // Bullet's step per shard on the executor, a collision across two shards (a move of two bodies).
  const Scenario s = sharded_fleet(1.0);
  expect_identical_for_any_thread_count(s);
  engine::Simulation sim(s, 2);
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.world().shards(), 2);
  EXPECT_EQ(sim.world().shard_of(15 * 16 + 3), sim.world().shard_of(16 * 16 + 3));
  EXPECT_EQ(sim.profile().threads(engine::Stage::Integrate), 2);
}

TEST(ThreadIdentity, TheStateHashSeesADifference) {
  // The comparison above can fail: a changed start changes the hash at once.
  Scenario s = free_fleet(0.01);
  const Trace a = fly(s, 1);
  s.initial[17].position_m[2] += 1e-9;
  const Trace b = fly(s, 1);
  EXPECT_NE(a.hashes.back(), b.hashes.back());
}

TEST(ThreadIdentity, WithTwoThreadsTheParallelStagesRanOnTwo) {
  // What --profile reports per stage: the most threads one call ran on.
  // Long enough that a worker that was asleep (or descheduled on a loaded machine) has joined by the end.
  const Trace fleet = fly(free_fleet(1.0), 2);
  // Control (each body's controller and allocation) and rotors (motor lag, rotor and drag loads)
  // split per body; sense, guide, monitor and the docking watch only in tasks of 256 bodies or
  // pairs (Simulation::kLightGrain), so 256 bodies run them inline.
  for (const engine::Stage stage : {engine::Stage::Control, engine::Stage::Rotors})
    EXPECT_EQ(fleet.profile.threads(stage), 2) << engine::kStageNames[static_cast<std::size_t>(stage)];
  for (const engine::Stage stage : {engine::Stage::Sense, engine::Stage::Guide, engine::Stage::Monitor})
    EXPECT_EQ(fleet.profile.threads(stage), 1) << engine::kStageNames[static_cast<std::size_t>(stage)];
  EXPECT_EQ(fleet.profile.threads(engine::Stage::Integrate), 1) << "Bullet's step is serial";
  EXPECT_EQ(fly(free_fleet(0.05), 1).profile.threads(engine::Stage::Control), 1);
  // (The level-5 body's four rotor blocks take about 4 us each: a worker that sleeps misses them,
  // so whether they shared the work is a figure of docs/performance.md, not an assertion here.
  // tests/engine/step_executor_test.cpp checks that blocks long enough do share.)
}

}  // namespace
}  // namespace ftasim::scenario
