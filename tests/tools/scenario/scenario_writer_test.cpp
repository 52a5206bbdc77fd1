// Tests of resolved_yaml: complete, commented, and read back by the loader into an equal Scenario.
#include "tools/scenario/scenario_writer.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include "tools/scenario/scenario_loader.h"

#ifndef FTASIM_SOURCE_DIR
#error "FTASIM_SOURCE_DIR must be defined as the repository root (a string literal)"
#endif

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

TEST(ScenarioWriter, EveryScenarioFileRoundTrips) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(FTASIM_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    const Scenario loaded = load_scenario(entry.path().string());
    const std::string text = resolved_yaml(loaded);
    Scenario again = parse_scenario(text, loaded.source);
    // The one field that may differ: the resolved file names rotor commands by absolute path.
    if (!loaded.sim.rotor_commands.empty()) {
      EXPECT_TRUE(fs::path(again.sim.rotor_commands.file).is_absolute());
      again.sim.rotor_commands.file = loaded.sim.rotor_commands.file;
    }
    EXPECT_EQ(again, loaded);
    EXPECT_EQ(resolved_yaml(again), text);  // a fixed point
  }
  EXPECT_GE(count, 3);
}

TEST(ScenarioWriter, FirstLineNamesTheSource) {
  const Scenario s = parse_scenario("format: ftasim/1\n", "scenarios/a.yaml");
  EXPECT_EQ(first_line(resolved_yaml(s)),
            "# Resolved scenario of scenarios/a.yaml: every key with the value used, defaults filled in.");
  EXPECT_EQ(first_line(resolved_yaml(Scenario{})),
            "# Resolved scenario of (built in code): every key with the value used, defaults filled in.");
}

TEST(ScenarioWriter, WritesEveryDefault) {
  const Scenario s = parse_scenario("format: ftasim/1\n", "m.yaml");
  const std::string text = resolved_yaml(s);
  // The default start, written to the last digit (its lowest point 1 m up: tests/tools/scenario/scenario_loader_test.cpp).
  const std::string position = fmt::format("    position_m: [0, 0, {}]\n", s.initial[0].position_m[2]);
  EXPECT_NE(text.find(position), std::string::npos) << position << "\nin\n" << text;
  for (const char* line : {"format: ftasim/1\n", "name: \"m\"\n", "    k_thrust_N_per_rad2s2: 1.716e-06\n",
                           "    k_drag_Nm_per_rad2s2: 2.4024e-08\n", "    efficiency: [0.38, 0.38, 0.38, 0.56]\n",
                           "    spin: [1, -1, 1, -1]\n", "    mode: auto\n", "    youngs_modulus_Pa: 150000000000\n",
                           "  representation: collapsed\n", "  - level: 0\n",
                           "payloads: []\n", "  seed: 1\n", "  dir: \"out\"\n", "    guidance: position\n",
                           "    waypoints: []\n", "controller:\n  type: pid\n  pid:\n    position_kp_per_s2: 2\n",
                           "    max_tilt_deg: 30\n", "    rate_ki_per_s2: 5\n",
                           "    rate_ki_per_s2: 5\n  lqr:\n    position_m: 0.1\n    velocity_m_s: 0.1\n    tilt_deg: 5\n"
                           "    yaw_deg: 5\n    rate_deg_s: 20\n    thrust_fraction: 0.5\n    torque_fraction: 0.5\ndocking:\n",
                           "docking:\n  capture_gap_m: 0.03\n  capture_lateral_m: 0.03\n  capture_attitude_deg: 5\n"
                           "  capture_closing_speed_m_s: 0.15\n  capture_rate_deg_s: 10\n  pull: constraint\n  pull_force_N: 2\n"
                           "  pull_torque_Nm: 0.1\n  pull_frequency_rad_s: 4\n  pull_damping_ratio: 1\n"
                           "  latch_gap_m: 0.005\n  latch_attitude_deg: 0.5\n  latch_speed_m_s: 0.05\n  latch_hold_s: 0.1\n"
                           "  capture_timeout_s: 3\n  release_gap_m: 0.05\n  standoff_m: 0.5\n  approach_speed_m_s: 0.1\nsim:\n",
                           "  # rotor_commands: none (the controller flies)\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
}

TEST(ScenarioWriter, AwkwardValuesRoundTripExactly) {
  Scenario s = parse_scenario("format: ftasim/1\nassembly: {level: 1}\ninitial: [{first_module: 0, position_m: [0, 0, 1]}, "
                              "{first_module: 1, position_m: [2, 0, 1]}, {first_module: 2, position_m: [0, 2, 1]}, "
                              "{first_module: 3, position_m: [2, 2, 1]}]\n",
                              "dir/odd.yaml");
  s.name = "quote \" backslash \\ tab \t newline \n unicode \xc3\xa9 #not a comment: [x]";
  s.description = "";
  s.module.rotor.k_thrust_N_per_rad2s2 = 0.1 + 0.2;  // 0.30000000000000004
  s.module.rotor.inertia_kgm2 = 5e-324;               // smallest subnormal
  s.module.geometry.submodule_edge_m = 1.0 / 3.0;
  s.module.parts.plate_offset_m = {-0.0, -1e-300, 99.99999999999999};  // within the documented +-100 m
  s.module.latch.mode = assembly::LatchMode::On;
  s.assembly.representation = Representation::Links;
  s.initial[2].rpy_deg = {180.0, -90.0, 359.99999999999994};
  s.initial[3].velocity_m_s = {999.9999999999999, 2.5e-7, 123.456789125};
  s.payloads = {Payload{"a", 0.1, 3, 1}, Payload{"b", 7.0, 0, 4}};
  s.initial[1].guidance = Guidance::Attitude;
  s.initial[1].waypoints = {Waypoint{0.0, {0.1, -0.0, 1e-300}, -720.0, {89.99999999999999, -1.0 / 3.0, 35999.99999999999}},
                            Waypoint{5e-324, {0, 0, 0}, 0.0, {0, 0, 0}}, Waypoint{1e300, {1, 2, 3}, 4.0, {5, 6, 7}}};
  // The pid controller, so that the loader does not design an LQR from the impossible weights below
  // (it still reads and checks every controller.lqr key).
  s.controller.type = ControllerType::Pid;
  s.controller.pid.position_ki_per_s3 = 0.0;
  s.controller.pid.max_tilt_deg = 89.99999999999999;
  s.controller.pid.rate_kp_per_s = 0.1 + 0.7;
  s.controller.lqr = {0.1 + 0.2, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, 2.0 / 3.0 * 1e-10, 0.49999999999999994,
                      7.0};
  // Docking thresholds that keep the cross-field rules (latch < capture < release < stand-off).
  s.docking = {0.1 + 0.2, 1e-300, 89.99999999999999, 5e-324, 1.7976931348623157e308, 1.0 / 3.0, 2.0 / 3.0 * 1e-10,
               0.49999999999999994, 7.0, 0.3, 1.0 / 7.0, 1e21, 123456789.125,
               1e-9, 0.7000000000000001, 1e300};
  s.sim.seed = std::numeric_limits<std::uint64_t>::max();
  s.sim.control_rate_hz = 1000.0 / 3.0;
  s.outputs.dir = "C:\\runs\\\"odd\"";
  const std::string text = resolved_yaml(s);
  const Scenario again = parse_scenario(text, s.source);
  EXPECT_EQ(again, s) << text;
  EXPECT_EQ(again.module.rotor.k_thrust_N_per_rad2s2, 0.1 + 0.2);
  EXPECT_EQ(again.controller.lqr, s.controller.lqr);
  EXPECT_EQ(again.docking, s.docking);
  EXPECT_EQ(again.name, s.name);
}

TEST(ScenarioWriter, WaypointsControllerAndRotorCommandsRoundTrip) {
  const fs::path dir = fs::temp_directory_path() / ("ftasim_writer_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "runs");
  std::string csv = "# sixteen rotors\nt";
  for (int r = 0; r < 16; ++r) csv += fmt::format(",w{}", r);
  for (const char* row : {"\n0", "\n0.1", "\n2.5"})
    for (int r = 0; r <= 16; ++r) csv += r == 0 ? std::string(row) : fmt::format(",{}.125", 400 + r);
  std::ofstream(dir / "runs" / "spin up.csv", std::ios::binary) << csv << "\n";
  const fs::path file = dir / "runs" / "case.yaml";
  std::ofstream(file) << R"(format: ftasim/1
assembly: {level: 1}
initial:
  - level: 1
    position_m: [0.5, 0, 1.5]
    rpy_deg: [0, 0, 30]
    guidance: attitude
    waypoints:
      - {t_s: 0}
      - {t_s: 2, rpy_deg: [10, 0, 30]}
      - {t_s: 4, position_m: [0.5, 0, 2], yaw_deg: 0.1}
controller:
  type: lqr
  pid: {max_tilt_deg: 20, rate_ki_per_s2: 0}
  lqr: {position_m: 0.05, rate_deg_s: 45.5, torque_fraction: 0.3}
sim:
  rotor_commands: "../runs/./spin up.csv"
)";
  // Loaded through a relative path with a ".." in it, as a command line might name it.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const Scenario loaded = load_scenario("runs/../runs/case.yaml");
  ASSERT_EQ(loaded.initial[0].waypoints.size(), 3u);
  EXPECT_EQ(loaded.controller.lqr, (LqrSpec{0.05, 0.1, 5.0, 5.0, 45.5, 0.5, 0.3}));
  EXPECT_EQ(loaded.initial[0].waypoints[0], (Waypoint{0.0, {0.5, 0.0, 1.5}, 30.0, {0.0, 0.0, 30.0}}));
  EXPECT_EQ(loaded.sim.rotor_commands.t_s, (std::vector<double>{0.0, 0.1, 2.5}));
  EXPECT_EQ(loaded.sim.rotor_commands.speed_rad_s.back(), 416.125);

  const std::string text = resolved_yaml(loaded);
  fs::current_path(cwd);  // the resolved file loads from anywhere: its CSV path is absolute
  const std::string absolute = (fs::canonical(dir) / "runs" / "spin up.csv").string();
  EXPECT_NE(text.find("  rotor_commands: \"" + absolute + "\"\n"), std::string::npos) << text;
  for (const char* line : {"    guidance: attitude\n", "      - t_s: 2\n        position_m: [0.5, 0, 1.5]\n"
                                                         "        yaw_deg: 30\n        rpy_deg: [10, 0, 30]\n",
                           "controller:\n  type: lqr\n", "    max_tilt_deg: 20\n", "    rate_ki_per_s2: 0\n",
                           "  lqr:\n    position_m: 0.05\n    velocity_m_s: 0.1\n", "    rate_deg_s: 45.5\n",
                           "    torque_fraction: 0.3\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;

  Scenario again = parse_scenario(text, loaded.source);
  // The table is the same; only `file` differs: as written in the source, absolute in the resolved file.
  EXPECT_EQ(again.sim.rotor_commands.file, absolute);
  EXPECT_EQ(loaded.sim.rotor_commands.file, "../runs/./spin up.csv");
  EXPECT_EQ(again.sim.rotor_commands.t_s, loaded.sim.rotor_commands.t_s);
  EXPECT_EQ(again.sim.rotor_commands.speed_rad_s, loaded.sim.rotor_commands.speed_rad_s);
  EXPECT_EQ(again.sim.rotor_commands.rotors, 16u);
  EXPECT_EQ(resolved_yaml(again), text);  // with the absolute path, a fixed point
  again.sim.rotor_commands.file = loaded.sim.rotor_commands.file;
  EXPECT_EQ(again, loaded);
  fs::remove_all(dir);
}

TEST(ScenarioWriter, DockingKeysRoundTrip) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\ndocking: {capture_gap_m: 0.025, pull: wrench, pull_frequency_rad_s: 3.5, pull_damping_ratio: 1.1, "
      "latch_hold_s: 0.15, standoff_m: 0.75}\n",
      "d.yaml");
  EXPECT_EQ(loaded.docking.pull, PullModel::Wrench);
  const std::string text = resolved_yaml(loaded);
  for (const char* line : {"docking:\n  capture_gap_m: 0.025\n", "  pull: wrench\n  pull_force_N: 2\n",
                           "  pull_frequency_rad_s: 3.5\n  pull_damping_ratio: 1.1\n",
                           "  latch_hold_s: 0.15\n", "  standoff_m: 0.75\n  approach_speed_m_s: 0.1\nsim:\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again.docking, loaded.docking);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
}

TEST(ScenarioWriter, FaultsRoundTrip) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\nassembly: {level: 1}\nfaults:\n  - {t_s: 2, rotors: [0, 5]}\n"
      "  - {from_s: 1, to_s: 3, module: 2, k: 3, mode: stuck, speed_rad_s: 400}\n"
      "  - {t_s: 4, module: 1, mode: degraded, factor: 0.7, detection: delayed, delay_s: 0.25}\n"
      "  - {t_s: 5, random: 3, mode: stuck, detection: never}\n",
      "f.yaml");
  const std::string text = resolved_yaml(loaded);
  for (const char* line : {"faults:\n  - t_s: 2\n    rotors: [0, 5]\n    mode: off\n    detection: immediate\n",
                           "  - from_s: 1\n    to_s: 3\n    module: 2\n    k: 3\n    mode: stuck\n    speed_rad_s: 400\n",
                           "    mode: degraded\n    factor: 0.7\n    detection: delayed\n    delay_s: 0.25\n",
                           "    random: 3\n    mode: stuck\n    # speed_rad_s: the speed the rotor had\n    detection: never\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again.faults, loaded.faults);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
  EXPECT_NE(resolved_yaml(parse_scenario("format: ftasim/1\n", "m.yaml")).find("\nfaults: []\n"), std::string::npos);
}

TEST(ScenarioWriter, UncertaintyAndWindRoundTripAndAreAbsentWhenNominal) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\nassembly: {level: 1}\nuncertainty:\n  modules:\n    - {}\n"
      "    - {thrust_factor: [0.9, 1, 1.05, 1], torque_factor: [1, 1.2, 1, 1], motor_time_constant_factor: [1, 1, 1, 2]}\n"
      "wind: {velocity_m_s: [3, -1, 0.5]}\n",
      "u.yaml");
  ASSERT_EQ(loaded.uncertainty.modules.size(), 2u);
  EXPECT_EQ(loaded.uncertainty.modules[0], ModuleUncertainty{});
  EXPECT_EQ(loaded.uncertainty.modules[1].thrust_factor[0], 0.9);
  EXPECT_EQ(loaded.uncertainty.modules[1].torque_factor[1], 1.2);
  EXPECT_EQ(loaded.uncertainty.modules[1].motor_time_constant_factor[3], 2.0);
  EXPECT_EQ(loaded.wind.velocity_m_s[1], -1.0);
  const std::string text = resolved_yaml(loaded);
  EXPECT_NE(text.find("wind:\n  velocity_m_s: [3, -1, 0.5]\n"), std::string::npos) << text;
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
  const std::string plain = resolved_yaml(parse_scenario("format: ftasim/1\n", "m.yaml"));
  EXPECT_EQ(plain.find("uncertainty:"), std::string::npos);
  EXPECT_EQ(plain.find("wind:"), std::string::npos);
}

TEST(ScenarioWriter, ASelfAssemblyRoundTripsWithItsGoalFreeModulesAndPlanning) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [1, 2, 3], yaw_deg: 30}}\ninitial:\n"
      "  - {first_module: free, on_ground: true, position_m: [-2, -2]}\n  - {first_module: free, position_m: [2, -2, 1]}\n"
      "  - {first_module: 3, position_m: [2, 2, 1]}\n  - {first_module: free, position_m: [-2, 2, 1]}\n"
      "planning: {planner: rrtstar, iterations: 321}\n",
      "g.yaml");
  const std::string text = resolved_yaml(loaded);
  for (const char* line : {"  goal:\n    position_m: [1, 2, 3]\n    yaw_deg: 30\n", "    first_module: free\n",
                           "    first_module: 3\n", "planning:\n  planner: rrtstar\n  iterations: 321\n",
                           "  # standoff_m: docking.standoff_m\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
  // Without a goal there is no planning section.
  EXPECT_EQ(resolved_yaml(parse_scenario("format: ftasim/1\n", "m.yaml")).find("planning:"), std::string::npos);
}

TEST(ScenarioWriter, AScatterRoundTripsWithoutDrawnModules) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n"
      "scatter: {count: 6, box: {min_m: [-4, -3, 1], max_m: [4, 3, 2]}, min_separation_m: 1.5, on_ground: false}\n",
      "s.yaml");
  const std::string text = resolved_yaml(loaded);
  EXPECT_NE(text.find("scatter:\n  count: 6\n  box:\n    min_m: [-4, -3, 1]\n    max_m: [4, 3, 2]\n  min_separation_m: 1.5\n"
                      "  on_ground: false\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("initial:"), std::string::npos);
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
}

TEST(ScenarioWriter, KnownFaultsRoundTripInTheirEntriesAndInTheScatter) {
  const std::string goal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n";
  const Scenario listed = parse_scenario(
      goal + "initial:\n  - {first_module: free, position_m: [-2, -2, 1], faults: [{k: 3, mode: degraded, factor: 0.5}]}\n"
             "  - {first_module: free, position_m: [2, -2, 1]}\n  - {first_module: free, position_m: [2, 2, 1]}\n"
             "  - {first_module: free, position_m: [-2, 2, 1]}\n",
      "k.yaml");
  const Scenario scattered = parse_scenario(
      goal + "scatter: {box: {min_m: [-4, -4, 0], max_m: [4, 4, 0]}, faulty: [{count: 2, faults: [{k: 1, mode: degraded}]}]}\n",
      "k.yaml");
  for (const Scenario* s : {&listed, &scattered}) {
    const std::string text = resolved_yaml(*s);
    EXPECT_NE(text.find("mode: degraded\n"), std::string::npos) << text;
    const Scenario again = parse_scenario(text, s->source);
    EXPECT_EQ(again, *s);
    EXPECT_EQ(resolved_yaml(again), text);
  }
}

TEST(ScenarioWriter, PathRoundTrips) {
  const Scenario loaded = parse_scenario(
      "format: ftasim/1\nassembly: {level: 1}\ninitial:\n  - {first_module: 0, path: linear, waypoints: [{t_s: 5}]}\n"
      "  - {first_module: 1, position_m: [3, 0, 1], guidance: attitude, path: smooth}\n"
      "  - {first_module: 2, position_m: [-3, 0, 1], path: steps}\n  - {first_module: 3, position_m: [0, 3, 1], path: spline}\n",
      "p.yaml");
  const std::string text = resolved_yaml(loaded);
  for (const char* line : {"    guidance: position\n    path: linear\n    waypoints:\n",
                           "    guidance: attitude\n    path: smooth\n    waypoints: []\n",
                           "    guidance: position\n    path: steps\n    waypoints: []\n",
                           "    guidance: position\n    path: spline\n    waypoints: []\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
  const Scenario again = parse_scenario(text, loaded.source);
  EXPECT_EQ(again.initial[0].path, Path::Linear);
  EXPECT_EQ(again.initial[1].path, Path::Smooth);
  EXPECT_EQ(again.initial[2].path, Path::Steps);
  EXPECT_EQ(again.initial[3].path, Path::Spline);
  EXPECT_EQ(again, loaded);
  EXPECT_EQ(resolved_yaml(again), text);
  // The default is written too (the resolved file shows every key).
  EXPECT_NE(resolved_yaml(parse_scenario("format: ftasim/1\n", "m.yaml")).find("    guidance: position\n    path: steps\n"),
            std::string::npos);
}

TEST(ScenarioWriter, ASourceWithANewlineStaysInTheComment) {
  Scenario s = parse_scenario("format: ftasim/1\n", "two\nlines.yaml");
  const std::string text = resolved_yaml(s);
  EXPECT_EQ(first_line(text), "# Resolved scenario of two lines.yaml: every key with the value used, defaults filled in.");
  EXPECT_EQ(parse_scenario(text, s.source), s);
}

TEST(ScenarioWriter, UnknownSectionNeverReachesTheWriter) {
  // The loader rejects the file before there is a Scenario to write.
  EXPECT_THROW(resolved_yaml(parse_scenario("format: ftasim/1\ngoals:\n  - {module: 0}\n", "g.yaml")), ScenarioError);
}

}  // namespace
}  // namespace ftasim::scenario
