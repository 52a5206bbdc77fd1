// End-to-end tests of `ftasim bench hover|free|merge|render`: the JSON keys, their consistency, and bad flags (no timings asserted).
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/cli/run_ftasim.h"

namespace {

using nlohmann::json;
using ftasim::testing::Result;

Result ftasim(const std::string& args) { return ftasim::testing::run_ftasim(args); }

const char* const kOurKeys[] = {"scene", "bodies", "modules", "rotors", "sim_s", "steps", "repeat", "threads",
                                "build_s", "wall_s", "steps_per_s", "rotor_steps_per_s", "real_time_factor",
                                "status", "position_error_m", "stages"};
const char* const kMujocoKeys[] = {"mujoco_build_s", "mujoco_wall_s", "mujoco_steps_per_s",
                                   "mujoco_rotor_steps_per_s", "mujoco_real_time_factor", "mujoco_status",
                                   "mujoco_position_error_m", "mujoco_physics_s", "mujoco_ground",
                                   "speedup_over_mujoco"};

TEST(BenchCommand, HoverJsonHasEveryFigureAndTheyAgree) {
  const Result r = ftasim("bench hover --level 1 --representation links --seconds 0.05 --repeat 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* k : kOurKeys) EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : kMujocoKeys) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["scene"], "hover");
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["representation"], "links");
  EXPECT_EQ(j["rotors"], 16);
  EXPECT_EQ(j["steps"], 50);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["mujoco_status"], "ok");
  EXPECT_EQ(j["mujoco_ground"], "plane");
  const double wall = j["wall_s"], mj_wall = j["mujoco_wall_s"];
  EXPECT_DOUBLE_EQ(j["steps_per_s"].get<double>(), 50 / wall);
  EXPECT_DOUBLE_EQ(j["rotor_steps_per_s"].get<double>(), 16 * 50 / wall);
  EXPECT_DOUBLE_EQ(j["real_time_factor"].get<double>(), 0.05 / wall);
  EXPECT_DOUBLE_EQ(j["speedup_over_mujoco"].get<double>(), mj_wall / wall);
  EXPECT_LE(j["mujoco_physics_s"].get<double>(), mj_wall);
  EXPECT_EQ(j["stages"]["integrate"]["calls"], 50);
}

TEST(BenchCommand, FreeWithoutMujocoHasOnlyOurFigures) {
  const Result r = ftasim("bench free --modules 4 --seconds 0.02 --no-mujoco --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* k : kOurKeys) EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : kMujocoKeys) EXPECT_FALSE(j.contains(k)) << k;
  EXPECT_EQ(j["scene"], "free");
  EXPECT_EQ(j["bodies"], 4);
  EXPECT_EQ(j["rotors"], 16);
}

TEST(BenchCommand, TableNamesTheSameFigures) {
  const Result r = ftasim("bench free --modules 1 --seconds 0.02 --mujoco-ground box");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* k : {"build_s", "wall_s", "steps_per_s", "rotor_steps_per_s", "real_time_factor",
                        "speedup_over_mujoco", "mujoco_physics_s", "ground: box"})
    EXPECT_NE(r.out.find(k), std::string::npos) << k << " in\n" << r.out;
}

TEST(BenchCommand, MergeTimesThreeMergesIntoOneAssembly) {
  const Result r = ftasim("bench merge --level 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["scene"], "merge");
  EXPECT_EQ(j["modules"], 16);
  EXPECT_EQ(j["merges"], 3);
  EXPECT_EQ(j["bodies_left"], 1);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["merge_wall_s"].size(), 3u);
  for (const auto& w : j["merge_wall_s"]) EXPECT_GT(w.get<double>(), 0.0);
  EXPECT_EQ(j["largest_merge_wall_s"], j["merge_wall_s"][2]);
  for (const char* args : {"bench merge --level 0", "bench merge", "bench merge --level 2 --representation rods"}) {
    const Result bad = ftasim(args);
    EXPECT_EQ(bad.exit_code, 2) << args << ": " << bad.err;
  }
}

TEST(BenchCommand, BadFlagsAreBadInput) {
  for (const char* args : {"bench free --modules 5", "bench free --modules 0", "bench hover", "bench hover --level 7",
                           "bench hover --level 1 --representation bodies", "bench hover --level 1 --seconds 0",
                           "bench hover --level 1 --mujoco-ground sand", "bench"}) {
    const Result r = ftasim(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  const Result r = ftasim("bench free --modules 48");
  EXPECT_NE(r.err.find("power of 4"), std::string::npos) << r.err;
  // Simulated times that are not numbers, not finite or beyond an hour: one short line, exit 2.
  for (const char* seconds : {"nan", "inf", "-1", "1e300", "3600.5", "abc"}) {
    const Result bad = ftasim(std::string("bench hover --level 0 --no-mujoco --seconds ") + seconds);
    EXPECT_EQ(bad.exit_code, 2) << seconds << ": " << bad.err;
    EXPECT_EQ(ftasim::testing::lines(bad.err), 1) << bad.err;
    EXPECT_NE(bad.err.find("expected a simulated time above 0 and at most 3600 s, got"), std::string::npos) << bad.err;
    EXPECT_LT(bad.err.size(), 200u) << bad.err;
  }
}

}  // namespace

namespace {

TEST(BenchCommand, RenderJsonCountsTheScenesInstances) {
  const auto d = ftasim::testing::scratch("bench_render");
  ASSERT_EQ(ftasim("run scenarios/dock_pair.yaml --out '" + d.string() + "'").exit_code, 0);
  const Result r = ftasim("bench render '" + (d / "replay.ftr").string() + "' --frames 3 --width 160 --height 90 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["modules"], 4);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["anti_aliasing"], "fxaa");
  // Four modules: 24 members, 4 rotors and 4 ports each.
  EXPECT_EQ(j["instances"], 4 * (24 + 4 + 4));
  EXPECT_GT(j["frames_per_second"].get<double>(), 0.0);
  EXPECT_GT(j["draw_ms"].get<double>(), 0.0);
  const Result bad = ftasim("bench render '" + (d / "replay.ftr").string() + "' --aa blur");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--aa"), std::string::npos) << bad.err;
}

}  // namespace

namespace {

// `bench faults` up to level 2: every task's row, its time and the answer it gave (the exact
// minimum of level 1 is the exhaustive search's, of level 2 the facet pass's; both proven).
TEST(BenchCommand, FaultsJsonListsEachTaskWithItsAnswer) {
  const Result r = ftasim("bench faults --max-level 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["scene"], "faults");
  ASSERT_EQ(j["tasks"].size(), 2u);
  for (const auto& t : j["tasks"]) {
    EXPECT_GT(t["wall_s"].get<double>(), 0.0);
    EXPECT_LE(t["level"].get<int>(), 2);
    EXPECT_EQ(t["answer"]["proven"], true);
    EXPECT_GT(t["answer"]["min_fatal"].get<int>(), 1);
  }
  EXPECT_EQ(j["tasks"][0]["task"], "min_fatal_exhaustive");
  EXPECT_EQ(j["tasks"][1]["rotors"], 64);
  EXPECT_EQ(ftasim("bench faults --max-level 0").exit_code, 2);
}

}  // namespace
