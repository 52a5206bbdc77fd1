// Saving and restoring the whole state: a run continued from a saved state steps exactly as the run it was saved from (mid-capture, after merges, resting and crashed on the ground).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/event_json.h"
#include "engine/recorder.h"
#include "engine/simulation.h"
#include "engine/state_file.h"
#include "engine/state_hash.h"
#include "tests/obstacle_shapes.h"
#include "tools/scenario/scenario_digest.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;
using engine::Simulation;

Scenario from_file(const std::string& name) {
  return load_scenario((fs::path(FTASIM_SOURCE_DIR) / "scenarios" / name).string());
}

std::string events_of(Simulation& sim) {
  std::string out;
  for (const engine::Event& e : sim.take_events()) out += engine::event_json(e) + "\n";
  return out;
}

// Flies `s` until `save_when` holds after a step (and then `extra` steps more), saves the state,
// restores it into a new simulation and steps both side by side for `seconds_after` (or to the
// end): the state hash after every step, the events and the summary must be the same. Returns
// the saved run's time at the save (NaN if save_when never held).
double expect_identical_continuation(const Scenario& s, const std::function<bool(const Simulation&)>& save_when, int extra,
                                     double seconds_after, int threads = 1) {
  Simulation original(s, threads);
  while (!original.finished() && !save_when(original)) original.step();
  for (int i = 0; i < extra && !original.finished(); ++i) original.step();
  EXPECT_FALSE(original.finished()) << "the run ended before its state was saved";
  if (original.finished()) return std::nan("");
  events_of(original);
  const engine::ScenarioSections sections = scenario_sections(s);
  const std::string saved = original.save_state(sections);
  const double saved_at_s = original.time_s();
  Simulation restored(s, saved, sections, threads);
  EXPECT_EQ(restored.steps(), original.steps());
  EXPECT_EQ(restored.state_hash(), original.state_hash()) << "restored at " << saved_at_s << " s";
  // Saving the restored state gives the same bytes: nothing of the state was lost on the way.
  EXPECT_EQ(restored.save_state(sections), saved);
  const std::int64_t until = std::llround((saved_at_s + seconds_after) * s.sim.physics_rate_hz);
  int differing = 0;
  while (!original.finished() && original.steps() < until) {
    original.step();
    restored.step();
    EXPECT_EQ(restored.finished(), original.finished());
    const std::uint64_t a = original.state_hash(), b = restored.state_hash();
    if (a != b && ++differing == 1)
      ADD_FAILURE() << "restored at " << saved_at_s << " s: the states differ from step " << original.steps() << " ("
                    << original.time_s() << " s) on";
    if (differing > 0) break;
    EXPECT_EQ(events_of(restored), events_of(original)) << "at " << original.time_s() << " s";
  }
  EXPECT_EQ(engine::run_summary(restored).dump(), engine::run_summary(original).dump());
  std::printf("saved at %.3f s, compared to %.3f s (%s)\n", saved_at_s, original.time_s(), engine::status_name(original.status()).data());
  return saved_at_s;
}

bool any_captured(const Simulation& sim) {
  for (const auto& d : sim.state().pairs)
    if (d.latch.state() == engine::LatchState::Captured) return true;
  return false;
}

TEST(StateRestore, MidCaptureContinuesIdentically) {
  const double t = expect_identical_continuation(from_file("dock_level1.yaml"), any_captured, 25, 1e9);
  EXPECT_GT(t, 0.0);
}

TEST(StateRestore, AfterMergesContinuesIdentically) {
  const Scenario s = from_file("dock_level2.yaml");
  const double t = expect_identical_continuation(s, [](const Simulation& sim) { return sim.merges() >= 2; }, 10, 12.0);
  EXPECT_GT(t, 0.0);
}

TEST(StateRestore, RestingOnTheGroundContinuesIdentically) {
  const Scenario s = from_file("takeoff_tour_landing.yaml");
  // Before the take-off (resting from the start), and after the landing (the contacts' warm start).
  expect_identical_continuation(s, [](const Simulation& sim) { return sim.time_s() >= 0.2; }, 0, 3.0);
  const double t = expect_identical_continuation(s, [](const Simulation& sim) { return sim.time_s() > 5.0 && sim.bodies_landed() == 1; },
                                                 200, 4.0);
  EXPECT_GT(t, 5.0);
}

TEST(StateRestore, CrashedBodyAmongFlyingOnesContinuesIdentically) {
  const Scenario s = from_file("one_of_four_crashes.yaml");
  const double t = expect_identical_continuation(s, [](const Simulation& sim) { return sim.bodies_crashed() == 1; }, 50, 1e9);
  EXPECT_GT(t, 0.0);
}

TEST(StateRestore, BackingOffAfterAFailedCaptureContinuesIdentically) {
  const Scenario s = from_file("dock_timeout.yaml");
  const double t = expect_identical_continuation(s, [](const Simulation& sim) {
    for (const auto& d : sim.state().pairs)
      if (d.latch.backing_off()) return true;
    return false;
  }, 5, 1e9);
  EXPECT_GT(t, 0.0);
}

// Two modules not meant to dock fly into each other and a third into a pillar: saved while the
// pair touches (the collision already counted), the restored run counts no collision again and
// sees the pillar strike as the original does.
TEST(StateRestore, AmidCollisionsContinuesIdentically) {
  Scenario s;
  s.name = "collisions";
  s.assembly.level = 2;
  const auto flying = [](int module, std::array<double, 3> from, std::array<double, 3> to) {
    InitialBody b;
    b.first_module = module;
    b.position_m = from;
    b.path = Path::Smooth;
    b.waypoints = {Waypoint{0.5, from, 0.0, {}}, Waypoint{4.5, to, 0.0, {}}};
    return b;
  };
  s.initial = {flying(0, {-1.5, 0, 2}, {1.5, 0, 2}), flying(4, {1.5, 0, 2}, {-1.5, 0, 2}), flying(8, {0, 4, 2}, {6, 4, 2})};
  s.obstacles = {ftasim::testing::cylinder({4, 4, 2.5}, 0.3, 5.0)};
  s.sim.duration_s = 6.0;
  const double t = expect_identical_continuation(s, [](const Simulation& sim) { return sim.collisions() >= 1; }, 3, 1e9);
  EXPECT_GT(t, 0.0);
  Simulation whole(s);
  while (!whole.finished()) whole.step();
  EXPECT_GE(whole.collisions(), 2);  // the pair and the pillar
  EXPECT_EQ(whole.bodies_crashed(), 1);
}

// The obstacles are part of what a continuation must share: a state saved among them is refused
// by the same scenario with a pillar moved, or without it.
TEST(StateRestore, AStateIsRefusedWithOtherObstacles) {
  Scenario s;
  s.assembly.level = 0;
  s.initial = {InitialBody{}};
  s.initial[0].position_m = {0, 0, 1.5};
  s.obstacles = {ftasim::testing::cylinder({1.0, 0, 1.0}, 0.3, 2.0)};
  s.sim.duration_s = 1.0;
  Simulation sim(s);
  for (int i = 0; i < 100; ++i) sim.step();
  const std::string saved = sim.save_state(scenario_sections(s));
  EXPECT_NO_THROW(Simulation(s, saved, scenario_sections(s)));
  Scenario moved = s;
  moved.obstacles[0].centre_m[0] = 1.5;
  Scenario none = s;
  none.obstacles.clear();
  for (const Scenario& other : {moved, none}) {
    try {
      Simulation restored(other, saved, scenario_sections(other));
      ADD_FAILURE() << "restored with other obstacles";
    } catch (const engine::StateFileError& e) {
      EXPECT_NE(std::string(e.what()).find("obstacles"), std::string::npos) << e.what();
    }
  }
}

TEST(StateRestore, OnTwoThreadsAsOnOne) {
  const double t = expect_identical_continuation(from_file("dock_level1.yaml"), any_captured, 25, 3.0, 2);
  EXPECT_GT(t, 0.0);
}

TEST(StateRestore, BodiesInShardsContinueIdentically) {
  // kShardMinBodies free Tetracopters: Bullet's worlds are two shards, and two bodies from the
  // two fly into each other (moved into one shard, in contact when the state is saved).
  Scenario s;
  s.name = "free-512-head-on";
  s.assembly.level = 5;
  for (int i = 0; i < engine::kShardMinBodies; ++i) {
    InitialBody b;
    b.first_module = i;
    b.position_m = {1.5 * (i % 16), 1.5 * (i / 16), 10.0};
    s.initial.push_back(b);
  }
  for (const int i : {15 * 16 + 3, 16 * 16 + 3}) {
    InitialBody& b = s.initial[static_cast<std::size_t>(i)];
    b.path = Path::Linear;
    b.waypoints = {Waypoint{0.0, b.position_m, 0.0, {}}, Waypoint{0.4, {1.5 * 3, 1.5 * 15.5, 10.0}, 0.0, {}}};
  }
  s.sim.duration_s = 1.0;
  const auto in_contact = [](const Simulation& sim) {
    Simulation& m = const_cast<Simulation&>(sim);
    return m.world().shards() == 2 && m.world().touches(15 * 16 + 3, 16 * 16 + 3);
  };
  const double t = expect_identical_continuation(s, in_contact, 3, 0.3, 2);
  EXPECT_GT(t, 0.0);
}

// A file with a valid checksum but a state ftasim would never write (here a body attitude that is
// not a unit quaternion) is refused, not flown.
TEST(StateRestore, AWellFramedButImpossibleStateIsRefused) {
  const Scenario s = from_file("hover_tetracopter.yaml");
  Simulation sim(s);
  for (int i = 0; i < 100; ++i) sim.step();
  const engine::ScenarioSections sections = scenario_sections(s);
  const std::string file = sim.save_state(sections);
  std::string body(engine::unframe_state(file, sections));
  const double w = sim.body_state(0).q_WB.w();
  char pattern[8];
  std::memcpy(pattern, &w, 8);
  const std::size_t at = body.find(std::string_view(pattern, 8));
  ASSERT_NE(at, std::string::npos);
  const double two = 2.0;
  std::memcpy(body.data() + at, &two, 8);
  try {
    Simulation restored(s, engine::frame_state(sections, body), sections);
    ADD_FAILURE() << "restored";
  } catch (const engine::StateFileError& e) {
    EXPECT_NE(std::string(e.what()).find("it does not hold a valid state: a body's attitude that is not a unit quaternion"),
              std::string::npos)
        << e.what();
  }
}

// Any one byte of a well-framed state changed (the checksum made anew, as a tool other than
// ftasim might write it): the restore either refuses it with a StateFileError or gives a
// simulation that steps; it never crashes, reads out of bounds or stops on a broken invariant.
// FTASIM_STATE_FUZZ=N changes N bytes of each state instead of 300 (a longer search by hand).
void expect_changed_bytes_refused_or_flown(const std::string& scenario, const std::function<bool(const Simulation&)>& save_when) {
  SCOPED_TRACE(scenario);
  const Scenario s = from_file(scenario);
  Simulation sim(s);
  while (!sim.finished() && !save_when(sim)) sim.step();
  ASSERT_FALSE(sim.finished());
  const engine::ScenarioSections sections = scenario_sections(s);
  const std::string body(engine::unframe_state(sim.save_state(sections), sections));
  std::uint64_t x = 0x9e3779b97f4a7c15ull;  // splitmix64: the test's own fixed sequence
  const auto next = [&] {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  const int changes = std::getenv("FTASIM_STATE_FUZZ") ? std::atoi(std::getenv("FTASIM_STATE_FUZZ")) : 300;
  int refused = 0, flown = 0;
  for (int k = 0; k < changes; ++k) {
    std::string changed = body;
    // A quarter of them in the structure at the start (merges, bodies, latch pairs, counts).
    const std::size_t at = next() % (k % 4 == 0 ? std::min<std::size_t>(changed.size(), 256) : changed.size());
    changed[at] = static_cast<char>(changed[at] ^ static_cast<char>(1 + next() % 255));
    try {
      Simulation restored(s, engine::frame_state(sections, changed), sections);
      for (int i = 0; i < 20 && !restored.finished(); ++i) restored.step();
      ++flown;
    } catch (const engine::StateFileError&) {
      ++refused;
    }
  }
  EXPECT_EQ(refused + flown, changes);
  EXPECT_GT(refused, 0);
  EXPECT_GT(flown, 0);  // most bytes are the digits of doubles: a state that flies elsewhere
}

TEST(StateRestore, AChangedByteIsRefusedOrFlownNeverACrash) {
  expect_changed_bytes_refused_or_flown("dock_level1.yaml", any_captured);
  expect_changed_bytes_refused_or_flown("dock_level2.yaml", [](const Simulation& sim) { return sim.merges() >= 2 && any_captured(sim); });
  expect_changed_bytes_refused_or_flown("takeoff_tour_landing.yaml",
                                        [](const Simulation& sim) { return sim.time_s() > 36.0 && sim.bodies_landed() == 1; });
}

}  // namespace
}  // namespace ftasim::scenario
