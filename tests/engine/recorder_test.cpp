// Tests of engine/recorder's replay header: a scenario's obstacles and its spline bodies' planned paths, as a short run writes them.
#include "engine/recorder.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "engine/body_runtime.h"
#include "engine/replay_file.h"
#include "engine/simulation.h"

namespace ftasim::engine {
namespace {

namespace fs = std::filesystem;

scenario::Waypoint waypoint(double t_s, double x, double y, double z) {
  scenario::Waypoint w;
  w.t_s = t_s;
  w.position_m = {x, y, z};
  return w;
}

// Four free Tetracopters 1.5 m apart at 1 m, a level-1 target: body 1 flies a spline from its
// start pose, body 3 a spline whose first waypoint is at t = 0, body 2 a linear path (no plan
// to draw), body 0 holds. A turned box and a pillar stand well away from them.
scenario::Scenario field() {
  scenario::Scenario s;
  s.name = "recorder-obstacles";
  s.assembly.level = 1;
  for (int m = 0; m < 4; ++m) {
    scenario::InitialBody b;
    b.level = 0;
    b.first_module = m;
    b.position_m = {1.5 * m, 0.0, 1.0};
    s.initial.push_back(b);
  }
  s.initial[1].path = scenario::Path::Spline;
  s.initial[1].waypoints = {waypoint(0.25, 1.6, 0.1, 1.1), waypoint(0.42, 1.7, 0.1, 1.2)};
  s.initial[3].path = scenario::Path::Spline;
  s.initial[3].waypoints = {waypoint(0.0, 4.5, 0.0, 1.0), waypoint(0.3, 4.5, 0.2, 1.0)};
  s.initial[2].path = scenario::Path::Linear;
  s.initial[2].waypoints = {waypoint(0.3, 3.0, 0.1, 1.0)};
  scenario::Obstacle box;
  box.centre_m = {0.0, 8.0, 1.0};
  box.size_m = {2.0, 0.5, 2.0};
  box.yaw_deg = 15.0;
  scenario::Obstacle pillar;
  pillar.shape = scenario::ObstacleShape::Cylinder;
  pillar.centre_m = {-6.0, -6.0, 1.5};
  pillar.radius_m = 0.4;
  pillar.height_m = 3.0;
  s.obstacles = {box, pillar};
  s.sim.duration_s = 0.5;
  return s;
}

// Flies the scenario as `ftasim run` does and returns the replay's path.
fs::path fly(const scenario::Scenario& s, const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("ftasim_recorder_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Simulation sim(s);
  RunRecorder recorder(dir.string(), sim);
  recorder.record(sim);
  recorder.events(sim);
  while (!sim.finished()) {
    sim.step();
    recorder.events(sim);
    if (sim.record_due() || sim.finished()) recorder.record(sim);
  }
  recorder.finish(sim);
  return dir;
}

TEST(RecorderReplayHeader, ObstaclesAreTheScenariosInTheirOrder) {
  const scenario::Scenario s = field();
  const fs::path dir = fly(s, "obstacles");
  const ReplayReader r((dir / "replay.ftr").string());
  const auto& got = r.header().obstacles;
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].shape, ReplayObstacleShape::Box);
  EXPECT_EQ(got[0].centre_m, s.obstacles[0].centre_m);
  EXPECT_EQ(got[0].size_m, s.obstacles[0].size_m);
  EXPECT_EQ(got[0].yaw_deg, 15.0);
  EXPECT_EQ(got[1].shape, ReplayObstacleShape::Cylinder);
  EXPECT_EQ(got[1].centre_m, s.obstacles[1].centre_m);
  EXPECT_EQ(got[1].radius_m, 0.4);
  EXPECT_EQ(got[1].height_m, 3.0);
  EXPECT_EQ(r.version_minor(), ftasim::engine::kReplayVersionMinor);  // obstacles since minor 2
  fs::remove_all(dir);
}

TEST(RecorderReplayHeader, EachSplineBodyHasItsReferenceSampledEveryTenthOfASecond) {
  const scenario::Scenario s = field();
  const fs::path dir = fly(s, "paths");
  const ReplayReader r((dir / "replay.ftr").string());
  const auto& paths = r.header().planned_paths;
  ASSERT_EQ(paths.size(), 2u);  // bodies 1 and 3: neither the holding body nor the linear one
  EXPECT_EQ(paths[0].body, 1);
  EXPECT_EQ(paths[1].body, 3);
  // To the last waypoint's time, which is sampled exactly; times as short decimals.
  EXPECT_EQ(paths[0].t_s, (std::vector<double>{0.0, 0.1, 0.2, 0.3, 0.4, 0.42}));
  EXPECT_EQ(paths[1].t_s, (std::vector<double>{0.0, 0.1, 0.2, 0.3}));
  for (const ReplayPlannedPath& p : paths) {
    const scenario::InitialBody& init = s.initial[static_cast<std::size_t>(p.body)];
    const assembly::FlightSpline spline = flight_spline_of(init);
    ASSERT_EQ(p.points_m.size(), p.t_s.size());
    for (std::size_t k = 0; k < p.t_s.size(); ++k) {
      const Eigen::Vector4d want = spline.at(p.t_s[k]).value;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(p.points_m[k][static_cast<std::size_t>(a)], want[a], 5e-7) << p.body << " " << k;
    }
    // Starts where the body starts (its spline from the start pose) and ends at its last waypoint.
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(p.points_m.front()[static_cast<std::size_t>(a)], init.position_m[static_cast<std::size_t>(a)], 5e-7);
      EXPECT_NEAR(p.points_m.back()[static_cast<std::size_t>(a)], init.waypoints.back().position_m[static_cast<std::size_t>(a)], 5e-7);
    }
  }
  // Body 1 moves between its samples: the path is the spline's, not its start repeated.
  EXPECT_GT(std::abs(paths[0].points_m[3][0] - paths[0].points_m[1][0]), 1e-3);
  fs::remove_all(dir);
}

TEST(RecorderReplayHeader, AScenarioWithoutThemWritesNeither) {
  scenario::Scenario s = field();
  s.obstacles.clear();
  for (auto& b : s.initial) b.path = scenario::Path::Linear;
  const fs::path dir = fly(s, "none");
  const ReplayReader r((dir / "replay.ftr").string());
  EXPECT_TRUE(r.header().obstacles.empty());
  EXPECT_TRUE(r.header().planned_paths.empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ftasim::engine
