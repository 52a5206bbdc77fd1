// Tests of load_scenario/parse_scenario: good files, defaults, and every class of bad input.
#include "tools/scenario/scenario_loader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "assembly/allocation.h"
#include "assembly/fractal.h"
#include "engine/body_model.h"
#include "engine/initial_contacts.h"
#include "engine/input_file.h"
#include "engine/simulation.h"
#include "tests/tools/scenario/scenario_error_text.h"
#include "tests/tools/scenario/odd_files.h"

#ifndef FTASIM_SOURCE_DIR
#error "FTASIM_SOURCE_DIR must be defined as the repository root (a string literal)"
#endif

namespace ftasim::scenario {
namespace {

namespace fs = std::filesystem;

using testing::error_of;

const std::string kHead = "format: ftasim/1\n";

fs::path scenarios_dir() { return fs::path(FTASIM_SOURCE_DIR) / "scenarios"; }

// ---- good input ----

// The module's circumradius by its own formula (0.5 sqrt(3/2) times the module's edge, 2a).
double module_circumradius_m(double submodule_edge_m) { return 0.5 * std::sqrt(1.5) * 2.0 * submodule_edge_m; }

TEST(ScenarioLoader, MinimalFileGivesTheStructDefaults) {
  const Scenario s = parse_scenario(kHead, "some/dir/minimal.yaml");
  Scenario expected;
  expected.source = "some/dir/minimal.yaml";
  expected.name = "minimal";
  expected.initial = {InitialBody{}};
  // The one Tetracopter's base corners (a third of its circumradius below its centre) 1 m up.
  ASSERT_EQ(s.initial.size(), 1u);
  EXPECT_NEAR(s.initial[0].position_m[2], 1.0 + module_circumradius_m(0.24455) / 3.0, 1e-12);
  expected.initial[0].position_m = {0.0, 0.0, s.initial[0].position_m[2]};
  EXPECT_EQ(s, expected);
  EXPECT_EQ(s.sim.seed, 1u);
  EXPECT_DOUBLE_EQ(s.module.rotor.k_thrust_N_per_rad2s2, 1.716e-6);
  EXPECT_EQ(s.outputs.dir, "out");
}

TEST(ScenarioLoader, AbsentInitialPutsTheWholeAssemblysLowestPointOneMetreUp) {
  // A centre at 1 m put levels 4 and up partly under the ground (level 4 reaches 1.6 m below
  // its centre); now every level, and every module size, starts with its lowest point 1 m up.
  for (const double edge : {0.24455, 0.01, 2.0}) {
    for (int level = 0; level <= kMaxLevel; ++level) {
      SCOPED_TRACE(fmt::format("edge {} m, level {}", edge, level));
      const Scenario s =
          parse_scenario(kHead + fmt::format("module: {{geometry: {{submodule_edge_m: {}}}}}\nassembly: {{level: {}}}\n",
                                             edge, level),
                         "a.yaml");
      ASSERT_EQ(s.initial.size(), 1u);
      EXPECT_EQ(s.initial[0].level, level);
      EXPECT_EQ(s.initial[0].first_module, 0);
      EXPECT_EQ(s.initial[0].position_m[0], 0.0);
      EXPECT_EQ(s.initial[0].position_m[1], 0.0);
      // The base corners of the big tetrahedron: 2^level module circumradii over 3 below the centre.
      EXPECT_NEAR(s.initial[0].position_m[2], 1.0 + std::ldexp(module_circumradius_m(edge), level) / 3.0, 1e-9);
      // And so the colliders the simulation builds: their lowest vertex at z = 1.
      if (level <= 4) {
        EXPECT_NEAR(engine::initial_overlaps(s, -1e9).at(0).lowest_z_m, 1.0, 1e-9);
      }
    }
  }
  EXPECT_NEAR(parse_scenario(kHead + "assembly: {level: 4}\n", "a.yaml").initial[0].position_m[2], 2.597394, 1e-6);
}

TEST(ScenarioLoader, AListedBodyWithoutPositionStartsAsTheWholeAssemblyWould) {
  // Its own level and attitude: a level-1 body of a level-2 target, and one upside down.
  const Scenario s = parse_scenario(kHead + "assembly: {level: 1}\ninitial: [{level: 1}]\n", "x.yaml");
  EXPECT_NEAR(s.initial[0].position_m[2], 1.0 + 2.0 * module_circumradius_m(0.24455) / 3.0, 1e-12);
  const Scenario flipped = parse_scenario(kHead + "initial: [{rpy_deg: [180, 0, 0]}]\n", "x.yaml");
  EXPECT_NEAR(flipped.initial[0].position_m[2], 1.0 + module_circumradius_m(0.24455), 1e-12);  // the apex down
  EXPECT_EQ(flipped.initial[0].position_m[0], 0.0);
}

TEST(ScenarioLoader, ReadsEveryKindOfValue) {
  const std::string text = kHead + R"(name: "my run"
description: a test
module:
  geometry: {submodule_edge_m: 0.25, rotor_radial_m: 0.13, rotor_plane_gap_m: 0.17}
  rotor:
    radius_m: 0.07
    k_thrust_N_per_rad2s2: 2e-6
    k_friction_Nm_s_per_rad: 0
    speed_min_rad_s: 0
    speed_max_rad_s: +3000.
    efficiency: [0.4, 0.4, .4, 1]
    spin: [-1, 1, -1, 1]
  drag: {linear_N_per_m2s2: [0.1, 0.2, 0.3], angular_Nm_per_rad2s2: [0, 0, 0]}
  parts: {battery_kg: 0.3, battery_size_m: [0.1, 0.04, 0.03], plate_offset_m: [0, 0, -0.01]}
  latch: {mass_kg: 0.04, mode: off}
  tube: {outer_diameter_m: 0.006, inner_diameter_m: 0, youngs_modulus_Pa: 7e10}
assembly: {level: 1, representation: links}
initial:
  - {level: 0, first_module: 3, position_m: [1, 2, 3], rpy_deg: [10, -20, 30]}
  - {level: 0, first_module: 0, velocity_m_s: [0.5, 0, 0], angular_velocity_rad_s: [0, 0, 0.1]}
  - {first_module: 1, position_m: [3, 0, 1]}
  - {first_module: 2, position_m: [-3, 0, 1]}
payloads:
  - {name: box, mass_kg: 1.25, module: 2, vertex: p1}
  - {name: "two", mass_kg: 0.5, module: 3}
docking: {capture_gap_m: 0.02, standoff_m: 0.75}
sim: {duration_s: 2.5, physics_rate_hz: 2000, control_rate_hz: 400, record_rate_hz: 100, seed: 18446744073709551615}
outputs: {dir: results/run1}
)";
  const Scenario s = parse_scenario(text, "x.yaml");
  EXPECT_EQ(s.name, "my run");
  EXPECT_EQ(s.description, "a test");
  EXPECT_EQ(s.module.geometry.submodule_edge_m, 0.25);
  EXPECT_EQ(s.module.rotor.radius_m, 0.07);
  EXPECT_EQ(s.module.rotor.k_thrust_N_per_rad2s2, 2e-6);
  EXPECT_EQ(s.module.rotor.k_drag_Nm_per_rad2s2, 0.014 * 1.716e-6);  // not given: default
  EXPECT_EQ(s.module.rotor.k_friction_Nm_s_per_rad, 0.0);
  EXPECT_EQ(s.module.rotor.speed_max_rad_s, 3000.0);
  EXPECT_EQ(s.module.rotor.efficiency, (std::array<double, 4>{0.4, 0.4, 0.4, 1.0}));
  EXPECT_EQ(s.module.rotor.spin, (std::array<int, 4>{-1, 1, -1, 1}));
  EXPECT_EQ(s.module.drag.linear_N_per_m2s2, (std::array<double, 3>{0.1, 0.2, 0.3}));
  EXPECT_EQ(s.module.parts.battery_kg, 0.3);
  EXPECT_EQ(s.module.parts.motor_kg, 0.032);
  EXPECT_EQ(s.module.parts.plate_offset_m, (std::array<double, 3>{0.0, 0.0, -0.01}));
  EXPECT_EQ(s.module.latch.mode, assembly::LatchMode::Off);
  EXPECT_EQ(s.module.latch.mass_kg, 0.04);
  EXPECT_EQ(s.module.tube.youngs_modulus_Pa, 7e10);
  EXPECT_EQ(s.assembly.level, 1);
  EXPECT_EQ(s.assembly.representation, Representation::Links);
  ASSERT_EQ(s.initial.size(), 4u);
  EXPECT_EQ(s.initial[0].first_module, 3);
  EXPECT_EQ(s.initial[0].rpy_deg, (std::array<double, 3>{10.0, -20.0, 30.0}));
  EXPECT_EQ(s.initial[1].angular_velocity_rad_s, (std::array<double, 3>{0.0, 0.0, 0.1}));
  EXPECT_EQ(s.initial[2].position_m, (std::array<double, 3>{3.0, 0.0, 1.0}));
  // A listed body without position_m: its lowest point 1 m up (this module's edge is 0.25 m).
  EXPECT_NEAR(s.initial[1].position_m[2], 1.0 + module_circumradius_m(0.25) / 3.0, 1e-12);
  ASSERT_EQ(s.payloads.size(), 2u);
  EXPECT_EQ(s.payloads[0].name, "box");
  EXPECT_EQ(s.payloads[0].vertex, 1);
  EXPECT_EQ(s.payloads[1].vertex, 4);
  EXPECT_EQ(s.payloads[1].mass_kg, 0.5);
  EXPECT_EQ(s.sim.duration_s, 2.5);
  EXPECT_EQ(s.sim.control_rate_hz, 400.0);
  EXPECT_EQ(s.sim.seed, 18446744073709551615u);
  EXPECT_EQ(s.outputs.dir, "results/run1");
  EXPECT_EQ(s.docking.capture_gap_m, 0.02);
  EXPECT_EQ(s.docking.standoff_m, 0.75);
  EXPECT_EQ(s.docking.latch_gap_m, 0.005);  // not given: default
}

TEST(ScenarioLoader, RatesWithinOnePartInABillionAreMultiples) {
  const Scenario s = parse_scenario(kHead + "sim: {physics_rate_hz: 1000, control_rate_hz: 333.3333333333333}\n", "x.yaml");
  EXPECT_EQ(s.sim.control_rate_hz, 333.3333333333333);
}

TEST(ScenarioLoader, DefaultScenarioFile) {
  const std::string path = (scenarios_dir() / "default.yaml").string();
  const Scenario s = load_scenario(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.assembly.level, 1);
  EXPECT_EQ(s.assembly.representation, Representation::Collapsed);
  ASSERT_EQ(s.initial.size(), 1u);
  EXPECT_EQ(s.initial[0].level, 1);
  EXPECT_EQ(s.initial[0].position_m, (std::array<double, 3>{0.0, 0.0, 1.5}));
  EXPECT_EQ(s.sim.duration_s, 10.0);
  EXPECT_TRUE(s.payloads.empty());
}

TEST(ScenarioLoader, TetracopterScenarioFile) {
  const Scenario s = load_scenario((scenarios_dir() / "hover_tetracopter.yaml").string());
  EXPECT_EQ(s.name, "hover_tetracopter");
  EXPECT_EQ(s.assembly.level, 0);
  ASSERT_EQ(s.initial.size(), 1u);
  EXPECT_EQ(s.initial[0].position_m, (std::array<double, 3>{0.0, 0.0, 1.0}));
}

TEST(ScenarioLoader, Level2PayloadScenarioFile) {
  const Scenario s = load_scenario((scenarios_dir() / "hover_level2_payload.yaml").string());
  EXPECT_EQ(s.assembly.level, 2);
  EXPECT_EQ(s.assembly.representation, Representation::Links);
  ASSERT_EQ(s.payloads.size(), 1u);
  EXPECT_EQ(s.payloads[0].mass_kg, 2.0);
  EXPECT_EQ(s.payloads[0].module, 15);  // base-4 digits 3 3: the top module
  EXPECT_EQ(s.payloads[0].vertex, 4);
}

TEST(ScenarioLoader, Level1PayloadScenarioFile) {
  const Scenario s = load_scenario((scenarios_dir() / "hover_level1_payload.yaml").string());
  EXPECT_EQ(s.assembly.level, 1);
  EXPECT_EQ(s.assembly.representation, Representation::Collapsed);
  ASSERT_EQ(s.initial.size(), 1u);
  EXPECT_EQ(s.initial[0].level, 1);
  ASSERT_EQ(s.payloads.size(), 1u);
  EXPECT_EQ(s.payloads[0].mass_kg, 1.0);
  EXPECT_EQ(s.payloads[0].module, 3);  // base-4 digit 3: the top module
  EXPECT_EQ(s.payloads[0].vertex, 4);
}

TEST(ScenarioLoader, EveryFileInScenariosLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(scenarios_dir())) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(load_scenario(entry.path().string()));
  }
  EXPECT_GE(count, 3);
}

// ---- file-level problems ----

TEST(ScenarioLoader, MissingFile) {
  const std::string path = (fs::temp_directory_path() / "ftasim_no_such_dir_xyz" / "none.yaml").string();
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open file: No such file or directory");
    EXPECT_EQ(e.file, path);
    EXPECT_EQ(e.line, 0);
    EXPECT_EQ(e.path, "");
  }
}

TEST(ScenarioLoader, ADirectoryIsNotAFile) {
  const std::string path = fs::temp_directory_path().string();
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": is a folder, not a file");
  }
}

// The one-line message load_scenario gives for the file at `path`, or "(no error)".
std::string load_error(const std::string& path) {
  try {
    load_scenario(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioLoader, DevicesAreRefusedBeforeTheyAreRead) {
  // Read, /dev/zero and /dev/urandom never end (1 GB of memory in 10 s before the check).
  EXPECT_EQ(load_error("/dev/zero"), "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(load_error("/dev/urandom"), "/dev/urandom: is a character device, not a regular file");
  EXPECT_EQ(load_error("/dev/null"), "/dev/null: is a character device, not a regular file");
}

TEST(ScenarioLoader, AFifoIsRefusedWithoutBlocking) {
  const fs::path dir = fs::temp_directory_path() / ("ftasim_loader_fifo_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path fifo = dir / "s.yaml";
  testing::make_fifo(fifo);
  EXPECT_EQ(testing::within_seconds(fifo, [&] { return load_error(fifo.string()); }),
            fifo.string() + ": is a FIFO, not a regular file");
  // As the rotor commands of a good scenario: refused at the key, the FIFO named.
  std::ofstream(dir / "t.yaml") << kHead << "sim:\n  rotor_commands: s.yaml\n";
  EXPECT_EQ(testing::within_seconds(fifo, [&] { return load_error((dir / "t.yaml").string()); }),
            (dir / "t.yaml").string() + ":3:3: sim.rotor_commands: \"" + fifo.string() + "\" is a FIFO, not a regular file");
  fs::remove_all(dir);
}

TEST(ScenarioLoader, AFileOverTheCapIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("ftasim_loader_cap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path big = dir / "big.yaml";
  testing::make_sparse_file(big, engine::kMaxScenarioBytes + (1u << 20));
  EXPECT_EQ(load_error(big.string()), big.string() + ": is 68157440 bytes (65.0 MiB), more than the 67108864 bytes (64.0 MiB) a scenario file may be");
  std::ofstream(dir / "t.yaml") << kHead << "sim:\n  rotor_commands: big.yaml\n";
  EXPECT_EQ(load_error((dir / "t.yaml").string()),
            (dir / "t.yaml").string() + ":3:3: sim.rotor_commands: \"" + big.string() +
                "\" is 68157440 bytes (65.0 MiB), more than the 67108864 bytes (64.0 MiB) a rotor-commands CSV may be");
  fs::remove_all(dir);
}

TEST(ScenarioLoader, LoadsFromATempFile) {
  const fs::path dir = fs::temp_directory_path() / ("ftasim_loader_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "tmp_case.yaml";
  std::ofstream(file) << kHead << "sim: {duration_s: 3}\n";
  const Scenario s = load_scenario(file.string());
  EXPECT_EQ(s.name, "tmp_case");
  EXPECT_EQ(s.sim.duration_s, 3.0);
  fs::remove_all(dir);
}

TEST(ScenarioLoader, SyntaxErrorAtTheParsersMark) {
  // yaml-cpp's words in plain ones (tests/tools/scenario/yaml_text_test.cpp has every kind).
  EXPECT_EQ(error_of("format: ftasim/1\nsim: [1, 2\nx: 3\n"),
            "x.yaml:2:6: this [ list is never closed: a \"]\" is missing (or a \",\" between two of its items)");
  EXPECT_EQ(error_of("format: ftasim/1\n name: 2\n"),
            "x.yaml:2:6: \"name\" is indented under \"format\" (line 1), which already has a value: is a section header "
            "missing above it, or is the line indented too far?");
}

TEST(ScenarioLoader, EmptyFile) {
  EXPECT_EQ(error_of(""), "x.yaml: the file is empty (it must at least say format: ftasim/1)");
  EXPECT_EQ(error_of("# only a comment\n"), "x.yaml: the file is empty (it must at least say format: ftasim/1)");
}

TEST(ScenarioLoader, SecondDocument) {
  EXPECT_EQ(error_of(kHead + "---\nname: b\n"),
            "x.yaml:3:1: a second YAML document: a scenario file holds one (remove the \"---\")");
}

TEST(ScenarioLoader, RootNotAMap) {
  EXPECT_EQ(error_of("- a\n- b\n"), "x.yaml:1:1: expected a map of sections at the top of the file, got a list");
  EXPECT_EQ(error_of("hello\n"), "x.yaml:1:1: expected a map of sections at the top of the file, got \"hello\"");
}

TEST(ScenarioLoader, FormatMissing) {
  EXPECT_EQ(error_of("name: x\n"), "x.yaml:1:1: format: required key is missing");
  EXPECT_EQ(error_of("# a comment first\n\nname: x\n"), "x.yaml:3:1: format: required key is missing");
}

TEST(ScenarioLoader, FormatWrong) {
  EXPECT_EQ(error_of("format: ftasim/2\n"), "x.yaml:1:1: format: expected \"ftasim/1\", got \"ftasim/2\"");
  EXPECT_EQ(error_of("format: 1\n"), "x.yaml:1:1: format: expected \"ftasim/1\", got 1");
}

TEST(ScenarioLoader, FormatIsCheckedBeforeAnythingElse) {
  EXPECT_EQ(error_of("faults: []\nformat: ftasim/0\n"), "x.yaml:2:1: format: expected \"ftasim/1\", got \"ftasim/0\"");
}

TEST(ScenarioLoader, ErrorCarriesItsParts) {
  try {
    parse_scenario(kHead + "module:\n  rotor:\n    k_thrust_N_per_rad2s2: abc\n", "scenarios/x.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scenarios/x.yaml:4:5: module.rotor.k_thrust_N_per_rad2s2: expected a number from 1e-12 to 1000 N/(rad/s)^2, got \"abc\"");
    EXPECT_EQ(e.file, "scenarios/x.yaml");
    EXPECT_EQ(e.line, 4);
    EXPECT_EQ(e.column, 5);
    EXPECT_EQ(e.path, "module.rotor.k_thrust_N_per_rad2s2");
    EXPECT_EQ(e.message, "expected a number from 1e-12 to 1000 N/(rad/s)^2, got \"abc\"");
  }
}

// ---- keys ----

TEST(ScenarioLoader, UnknownKeyWithSuggestion) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    radius_m: 0.07\n    k_thrst: 2e-6\n"),
            "x.yaml:5:5: module.rotor: unknown key \"k_thrst\"; did you mean \"k_thrust_N_per_rad2s2\"?");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 0\n    positon_m: [0, 0, 1]\n"),
            "x.yaml:4:5: initial[0]: unknown key \"positon_m\"; did you mean \"position_m\"?");
  EXPECT_EQ(error_of(kHead + "sim:\n  duration: 5\n"),
            "x.yaml:3:3: sim: unknown key \"duration\"; did you mean \"duration_s\"?");
}

TEST(ScenarioLoader, UnknownSectionWithoutSuggestion) {
  EXPECT_EQ(error_of(kHead + "weather:\n  - {wind_m_s: 3}\n"), "x.yaml:2:1: unknown key \"weather\"");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 1, colour: red}\n"), "x.yaml:2:22: assembly: unknown key \"colour\"");
}

TEST(ScenarioLoader, MisspellingsComeBeforeTheErrorsTheyCause) {
  EXPECT_EQ(error_of("fromat: ftasim/1\n"), "x.yaml:1:1: unknown key \"fromat\"; did you mean \"format\"?");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 2\nasembly: {level: 2}\n"),
            "x.yaml:4:1: unknown key \"asembly\"; did you mean \"assembly\"?");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mas_kg: 1, module: 0}\n"),
            "x.yaml:3:15: payloads[0]: unknown key \"mas_kg\"; did you mean \"mass_kg\"?");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor: {speed_min_rad_s: 3000, speed_max: 3500}\n"),
            "x.yaml:3:34: module.rotor: unknown key \"speed_max\"; did you mean \"speed_max_rad_s\"?");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 2}\ninitial:\n  - {levl: 1, first_module: 4}\n"),
            "x.yaml:4:6: initial[0]: unknown key \"levl\"; did you mean \"level\"?");
  EXPECT_EQ(error_of(kHead + "sim: {physics_rate_hz: 999, seeed: 2}\n"),
            "x.yaml:2:29: sim: unknown key \"seeed\"; did you mean \"seed\"?");
}

TEST(ScenarioLoader, DuplicateKey) {
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: 1\n  level: 2\n"),
            "x.yaml:4:3: assembly.level: duplicate key \"level\" (first at line 3)");
  EXPECT_EQ(error_of(kHead + "sim: {}\nformat: ftasim/1\n"), "x.yaml:3:1: format: duplicate key \"format\" (first at line 1)");
}

TEST(ScenarioLoader, RequiredKeyMissingAtTheParentMap) {
  EXPECT_EQ(error_of(kHead + "payloads:\n  - name: box\n    module: 0\n"), "x.yaml:3:5: payloads[0].mass_kg: required key is missing");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {mass_kg: 1, module: 0}\n"), "x.yaml:3:5: payloads[0].name: required key is missing");
}

// ---- types ----

TEST(ScenarioLoader, SectionNotAMap) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor: [1, 2]\n"), "x.yaml:3:3: module.rotor: expected a map, got a list");
  EXPECT_EQ(error_of(kHead + "sim: 5\n"), "x.yaml:2:1: sim: expected a map, got 5");
  EXPECT_EQ(error_of(kHead + "sim:\n"), "x.yaml:2:1: sim: expected a map, got nothing");
  EXPECT_EQ(error_of(kHead + "initial: {level: 0}\n"), "x.yaml:2:1: initial: expected a list, got a map");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - box\n"), "x.yaml:3:5: payloads[0]: expected a map, got \"box\"");
}

TEST(ScenarioLoader, StringWhereANumberIsExpected) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    k_thrust_N_per_rad2s2: abc\n"),
            "x.yaml:4:5: module.rotor.k_thrust_N_per_rad2s2: expected a number from 1e-12 to 1000 N/(rad/s)^2, got \"abc\"");
}

TEST(ScenarioLoader, QuotedNumberIsAString) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    radius_m: \"0.07\"\n"),
            "x.yaml:4:5: module.rotor.radius_m: expected a number from 0.001 to 10 m, got \"0.07\" "
            "(a quoted string: write the number without quotes)");
  EXPECT_EQ(error_of(kHead + "assembly: {level: '1'}\n"),
            "x.yaml:2:12: assembly.level: expected an integer, got \"1\" (a quoted string: write the number without quotes)");
}

TEST(ScenarioLoader, NonFiniteRejected) {
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: .inf\n"),
            "x.yaml:3:3: sim.duration_s: expected a positive number, got .inf (numbers must be finite)");
  EXPECT_EQ(error_of(kHead + "initial:\n  - position_m: [0, .NaN, 1]\n"),
            "x.yaml:3:21: initial[0].position_m[1]: expected a number from -5000 to 5000 m, got .NaN (numbers must be finite)");
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: 1e999\n"),
            "x.yaml:3:3: sim.duration_s: expected a positive number, got 1e999 (beyond the range of a double)");
}

TEST(ScenarioLoader, IntegersMustBeIntegers) {
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: 1.5\n"), "x.yaml:3:3: assembly.level: expected an integer, got 1.5");
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: 1e0\n"), "x.yaml:3:3: assembly.level: expected an integer, got 1e0");
  EXPECT_EQ(error_of(kHead + "sim: {seed: 2.0}\n"),
            "x.yaml:2:7: sim.seed: expected an integer from 0 to 18446744073709551615, got 2.0");
}

TEST(ScenarioLoader, BooleansAreNotNumbers) {
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: true\n"), "x.yaml:3:3: sim.duration_s: expected a positive number, got true");
  EXPECT_EQ(error_of(kHead + "assembly: {level: yes}\n"), "x.yaml:2:12: assembly.level: expected an integer, got yes");
}

TEST(ScenarioLoader, LatchLoadsAreTrueOrFalse) {
  EXPECT_EQ(error_of(kHead + "outputs:\n  latch_loads: yes\n"),
            "x.yaml:3:3: outputs.latch_loads: expected one of true, false, got yes");
  EXPECT_EQ(error_of(kHead + "outputs:\n  latch_load: true\n"), "x.yaml:3:3: outputs: unknown key \"latch_load\"; did you mean \"latch_loads\"?");
}

TEST(ScenarioLoader, UncertaintyAndWindAreCheckedAtTheirKeys) {
  EXPECT_EQ(error_of(kHead + "uncertainty:\n  modules:\n    - {thrust_factor: [1, 1, 0, 1]}\n"),
            "x.yaml:4:30: uncertainty.modules[0].thrust_factor[2]: expected a number from 0.1 to 10, got 0");
  EXPECT_EQ(error_of(kHead + "uncertainty:\n  modules: [{}, {}]\n"),
            "x.yaml:3:3: uncertainty.modules: 2 entries for 1 module: at most one per module");
  EXPECT_EQ(error_of(kHead + "uncertainty:\n  modules: [{mass_factor: 1}]\n"),
            "x.yaml:3:14: uncertainty.modules[0]: unknown key \"mass_factor\"");
  EXPECT_EQ(error_of(kHead + "wind: {velocity_m_s: [200, 0, 0]}\n"),
            "x.yaml:2:23: wind.velocity_m_s[0]: expected a number from -100 to 100 m/s, got 200");
}

TEST(ScenarioLoader, FixedLengthLists) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 0\n    position_m: [0, 1]\n"),
            "x.yaml:4:5: initial[0].position_m: expected a list of 3 numbers, got 2 items");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor: {spin: [1]}\n"),
            "x.yaml:3:11: module.rotor.spin: expected a list of 4 integers, got 1 item");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 0\n    position_m: 1\n"),
            "x.yaml:4:5: initial[0].position_m: expected a list of 3 numbers, got 1");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 0\n    position_m: [0, x, 1]\n"),
            "x.yaml:4:21: initial[0].position_m[1]: expected a number from -5000 to 5000 m, got \"x\"");
}

TEST(ScenarioLoader, EmptyValues) {
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s:\n  seed: 3\n"), "x.yaml:3:3: sim.duration_s: expected a positive number, got nothing");
  EXPECT_EQ(error_of(kHead + "name:\n"), "x.yaml:2:1: name: expected a string, got nothing");
  EXPECT_EQ(error_of(kHead + "sim: {duration_s: ~}\n"), "x.yaml:2:7: sim.duration_s: expected a positive number, got nothing");
  EXPECT_EQ(error_of(kHead + "outputs: {dir: \"\"}\n"), "x.yaml:2:11: outputs.dir: expected a non-empty string, got \"\"");
}

TEST(ScenarioLoader, StringsMustBeScalars) {
  EXPECT_EQ(error_of(kHead + "name: [a, b]\n"), "x.yaml:2:1: name: expected a string, got a list");
}

// ---- ranges ----

TEST(ScenarioLoader, NumbersOutOfRange) {
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: -3\n"), "x.yaml:3:3: sim.duration_s: expected a positive number, got -3");
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: 0\n"), "x.yaml:3:3: sim.duration_s: expected a positive number, got 0");
  EXPECT_EQ(error_of(kHead + "module:\n  parts: {motor_kg: -0.001}\n"),
            "x.yaml:3:11: module.parts.motor_kg: expected a number from 0 to 10000 kg, got -0.001");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    efficiency: [0.4, 0.4, 1.2, 0.5]\n"),
            "x.yaml:4:28: module.rotor.efficiency[2]: expected a number from 0.01 to 1, got 1.2");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    efficiency: [0, 0.4, 0.4, 0.5]\n"),
            "x.yaml:4:18: module.rotor.efficiency[0]: expected a number from 0.01 to 1, got 0");
  EXPECT_EQ(error_of(kHead + "module:\n  parts: {battery_size_m: [0.1, 0, 0.1]}\n"),
            "x.yaml:3:33: module.parts.battery_size_m[1]: expected a number from 0.0001 to 100 m, got 0");
}

TEST(ScenarioLoader, IntegersOutOfRange) {
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: 9\n"), "x.yaml:3:3: assembly.level: expected an integer from 0 to 6, got 9");
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: -1\n"), "x.yaml:3:3: assembly.level: expected an integer from 0 to 6, got -1");
  EXPECT_EQ(error_of(kHead + "assembly:\n  level: 99999999999999999999\n"),
            "x.yaml:3:3: assembly.level: expected an integer from 0 to 6, got 99999999999999999999");
  EXPECT_EQ(error_of(kHead + "sim:\n  seed: -1\n"),
            "x.yaml:3:3: sim.seed: expected an integer from 0 to 18446744073709551615, got -1");
  EXPECT_EQ(error_of(kHead + "sim:\n  seed: 18446744073709551616\n"),
            "x.yaml:3:3: sim.seed: expected an integer from 0 to 18446744073709551615, got 18446744073709551616");
}

TEST(ScenarioLoader, EnumsOutOfRange) {
  EXPECT_EQ(error_of(kHead + "assembly:\n  representation: link\n"),
            "x.yaml:3:3: assembly.representation: expected one of collapsed, links, got \"link\"");
  EXPECT_EQ(error_of(kHead + "module:\n  latch: {mode: true}\n"),
            "x.yaml:3:11: module.latch.mode: expected one of auto, on, off, got true");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mass_kg: 1, module: 0, vertex: p5}\n"),
            "x.yaml:3:38: payloads[0].vertex: expected one of p1, p2, p3, p4, got \"p5\"");
}

TEST(ScenarioLoader, SpinIsPlusOrMinusOne) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    spin: [1, -1, 2, -1]\n"),
            "x.yaml:4:19: module.rotor.spin[2]: expected 1 or -1, got 2");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    spin: [1, -1, 0.5, -1]\n"),
            "x.yaml:4:19: module.rotor.spin[2]: expected an integer, got 0.5");
}

// ---- rules across fields ----

TEST(ScenarioLoader, RotorSpeedMaxAboveMin) {
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    speed_max_rad_s: 50\n"),
            "x.yaml:4:5: module.rotor.speed_max_rad_s: expected a number greater than speed_min_rad_s (100), got 50");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor:\n    speed_min_rad_s: 3000\n"),
            "x.yaml:4:5: module.rotor.speed_min_rad_s: expected a number less than speed_max_rad_s (2930), got 3000");
  EXPECT_EQ(error_of(kHead + "module:\n  rotor: {speed_min_rad_s: 500, speed_max_rad_s: 500}\n"),
            "x.yaml:3:33: module.rotor.speed_max_rad_s: expected a number greater than speed_min_rad_s (500), got 500");
}

TEST(ScenarioLoader, TubeInnerBelowOuter) {
  EXPECT_EQ(error_of(kHead + "module:\n  tube:\n    inner_diameter_m: 0.005\n"),
            "x.yaml:4:5: module.tube.inner_diameter_m: expected a number less than outer_diameter_m (0.005), got 0.005");
  EXPECT_EQ(error_of(kHead + "module:\n  tube:\n    outer_diameter_m: 0.002\n"),
            "x.yaml:4:5: module.tube.outer_diameter_m: expected a number greater than inner_diameter_m (0.003), got 0.002");
}

TEST(ScenarioLoader, PartsMustWeighSomething) {
  EXPECT_EQ(error_of(kHead + "module:\n  parts: {motor_kg: 0, propeller_kg: 0, esc_kg: 0, arm_mounts_kg: 0, tube_kg: 0,"
                             " connectors_kg: 0, battery_kg: 0, electronics_kg: 0, wiring_kg: 0}\n"),
            "x.yaml:3:3: module.parts: the module's parts weigh 0 kg in total: a module weighs at least 0.0001 kg (0.1 g)");
}

TEST(ScenarioLoader, RatesMustDivideThePhysicsRate) {
  EXPECT_EQ(error_of(kHead + "sim:\n  control_rate_hz: 300\n"),
            "x.yaml:3:3: sim.control_rate_hz: expected a rate that divides physics_rate_hz (1000) a whole number of times, got 300");
  EXPECT_EQ(error_of(kHead + "sim:\n  physics_rate_hz: 750\n"),
            "x.yaml:3:3: sim.physics_rate_hz: expected a whole multiple of control_rate_hz (500), got 750");
  EXPECT_EQ(error_of(kHead + "sim:\n  record_rate_hz: 2000\n"),
            "x.yaml:3:3: sim.record_rate_hz: expected a rate that divides physics_rate_hz (1000) a whole number of times, got 2000");
}

TEST(ScenarioLoader, InitialBodyLevelAndFirstModule) {
  EXPECT_EQ(error_of(kHead + "assembly: {level: 1}\ninitial:\n  - level: 2\n"),
            "x.yaml:4:5: initial[0].level: expected an integer from 0 to 1 (the assembly's level), got 2");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 1\n"),
            "x.yaml:3:5: initial[0].level: expected 0 (the assembly's level), got 1");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 2}\ninitial:\n  - level: 1\n    first_module: 6\n"),
            "x.yaml:5:5: initial[0].first_module: expected a multiple of 4 (a level-1 body starts at a multiple of 4^1), got 6");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 2}\ninitial:\n  - level: 1\n    first_module: 16\n"),
            "x.yaml:4:5: initial[0].level: expected 0: module 16 is beyond the target's modules 0..15, so it is a spare, a "
            "single module, got 1");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 2}\ninitial:\n  - level: 1\n    first_module: 40\n"),
            "x.yaml:5:5: initial[0].first_module: expected an integer from 0 to 16 (a level-2 assembly has 16 modules, then the "
            "spares' ids), got 40");
}

// Spares in a scripted scenario (as a plan writes the modules it leaves out): single modules with
// the ids after the target's, each once, without a gap; their rotors follow the target's.
TEST(ScenarioLoader, SparesFollowTheTargetsModules) {
  const std::string bodies = "assembly: {level: 1}\ninitial:\n  - {level: 1}\n";
  const Scenario s = parse_scenario(kHead + bodies + "  - {first_module: 4, position_m: [3, 0, 1]}\n  - {first_module: 5, position_m: [-3, 0, 1]}\n"
                                                     "faults:\n  - {t_s: 1, module: 5, k: 2, mode: off}\n  - {t_s: 1, rotors: [23]}\n",
                                    "x.yaml");
  ASSERT_EQ(s.initial.size(), 3u);
  EXPECT_EQ(s.initial[2].first_module, 5);
  EXPECT_EQ(s.faults[1].rotors, std::vector<int>{23});
  EXPECT_EQ(error_of(kHead + bodies + "  - {first_module: 5, position_m: [3, 0, 1]}\n"),
            "x.yaml:5:6: initial[1].first_module: spare module 5 after module 3: the spares' ids follow the target's (4..) "
            "without a gap, so module 4 is missing");
  EXPECT_NE(error_of(kHead + bodies + "  - {first_module: 4, position_m: [3, 0, 1]}\nfaults:\n  - {t_s: 1, rotors: [20]}\n")
                .find("expected an integer from 0 to 19 (a level-1 assembly and 1 spare have 20 rotors, 4 per module)"),
            std::string::npos);
  EXPECT_EQ(error_of(kHead + bodies + "  - {first_module: 4, position_m: [3, 0, 1]}\n  - {first_module: 4, position_m: [-3, 0, 1]}\n"),
            "x.yaml:6:6: initial[2].first_module: module 4 already belongs to initial[1]");
}

TEST(ScenarioLoader, InitialBodiesMustNotShareModules) {
  EXPECT_EQ(error_of(kHead + "assembly: {level: 2}\ninitial:\n  - level: 1\n    first_module: 4\n  - level: 1\n    first_module: 4\n"),
            "x.yaml:7:5: initial[1].first_module: modules 4..7 already belong to initial[0]");
  EXPECT_EQ(error_of(kHead + "assembly: {level: 1}\ninitial:\n  - {first_module: 2}\n  - {level: 1}\n"),
            "x.yaml:5:5: initial[1].first_module: module 2 already belongs to initial[0]");
}

TEST(ScenarioLoader, InitialBodiesMustCoverTheAssembly) {
  EXPECT_EQ(error_of(kHead + "assembly: {level: 1}\ninitial:\n  - {first_module: 0}\n  - {first_module: 2}\n  - {first_module: 1}\n"),
            "x.yaml:3:1: initial: module 3 is in no initial body (every module of the level-1 assembly, 0..3, must be in one)");
  EXPECT_EQ(error_of(kHead + "initial: []\n"),
            "x.yaml:2:1: initial: module 0 is in no initial body (every module of the level-0 assembly, 0..0, must be in one)");
}

TEST(ScenarioLoader, PayloadRules) {
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mass_kg: 1, module: 4}\n"),
            "x.yaml:3:27: payloads[0].module: expected 0 (a level-0 assembly has 1 module), got 4");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mass_kg: 0, module: 0}\n"),
            "x.yaml:3:15: payloads[0].mass_kg: expected a number greater than 0 and at most 10000 kg, got 0");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mass_kg: 1, module: 0}\n  - {name: a, mass_kg: 2, module: 0}\n"),
            "x.yaml:4:6: payloads[1].name: duplicate payload name \"a\" (first in payloads[0])");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: \"\", mass_kg: 1, module: 0}\n"),
            "x.yaml:3:6: payloads[0].name: expected a non-empty string, got \"\"");
}


// ---- physical ranges ----

TEST(ScenarioLoader, DurationsAndRatesWhoseStepsDoNotFit) {
  // 1e16 s at 1000 Hz is beyond 2^63 steps: it ran one step and said ok.
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: 1e16\n"),
            "x.yaml:3:3: sim.duration_s: expected a duration of at most 2^53 physics steps (9007199254740.992 s at "
            "physics_rate_hz 1000), so that the step count and the time stay exact, got 1e16");
  EXPECT_EQ(error_of(kHead + "sim: {duration_s: 1e10, physics_rate_hz: 1e6, control_rate_hz: 1e3}\n"),
            "x.yaml:2:7: sim.duration_s: expected a duration of at most 2^53 physics steps (9007199254.740992 s at "
            "physics_rate_hz 1000000), so that the step count and the time stay exact, got 1e10");
  EXPECT_EQ(parse_scenario(kHead + "sim: {duration_s: 9007199254740}\n", "x.yaml").sim.duration_s, 9007199254740.0);
  EXPECT_EQ(error_of(kHead + "sim: {duration_s: 9007199254741}\n").substr(0, 50),
            "x.yaml:2:7: sim.duration_s: expected a duration of");
  // 1e308 Hz ran one step of 1e-308 s.
  EXPECT_EQ(error_of(kHead + "sim:\n  physics_rate_hz: 1e308\n"),
            "x.yaml:3:3: sim.physics_rate_hz: expected a number from 1 to 1e6 Hz, got 1e308");
  EXPECT_EQ(error_of(kHead + "sim:\n  physics_rate_hz: 0.5\n"),
            "x.yaml:3:3: sim.physics_rate_hz: expected a number from 1 to 1e6 Hz, got 0.5");
  EXPECT_EQ(error_of(kHead + "sim:\n  control_rate_hz: 1e-300\n"),
            "x.yaml:3:3: sim.control_rate_hz: expected a number from 0.001 to 1e6 Hz, got 1e-300");
  EXPECT_EQ(error_of(kHead + "sim:\n  record_rate_hz: 1e-4\n"),
            "x.yaml:3:3: sim.record_rate_hz: expected a number from 0.001 to 1e6 Hz, got 1e-4");
  // Shorter than one physics step.
  EXPECT_EQ(error_of(kHead + "sim:\n  duration_s: 0.0009\n"),
            "x.yaml:3:3: sim.duration_s: expected a duration of at least one physics step (0.001 s at physics_rate_hz "
            "1000), got 0.0009");
  EXPECT_EQ(error_of(kHead + "sim: {duration_s: 1e-300}\n").substr(0, 63),
            "x.yaml:2:7: sim.duration_s: expected a duration of at least one");
  // One step is enough, and it runs exactly one step of simulated time.
  engine::Simulation one(parse_scenario(kHead + "initial: [{position_m: [0, 0, 1]}]\nsim: {duration_s: 0.001}\n", "x.yaml"));
  one.step();
  EXPECT_TRUE(one.finished());
  EXPECT_EQ(one.steps(), 1);
  EXPECT_EQ(one.time_s(), 0.001);
}

// Every module key and its range: the words, the smallest and the largest value taken.
struct RangeCase {
  const char* section;
  const char* key;
  int items;  // 0: a number; else a list of this many
  const char* words;
  const char* lo;
  const char* hi;
  const char* too_small;
  const char* too_large;
};

const RangeCase kModuleRanges[] = {
    {"geometry", "submodule_edge_m", 0, "a number from 0.01 to 100 m", "0.01", "100", "1e-300", "1e300"},
    {"geometry", "rotor_radial_m", 0, "a number from 0.001 to 100 m", "0.001", "100", "1e-300", "1e300"},
    {"geometry", "rotor_plane_gap_m", 0, "a number from 0.001 to 100 m", "0.001", "100", "0", "101"},
    {"rotor", "radius_m", 0, "a number from 0.001 to 10 m", "0.001", "10", "0.0009", "11"},
    {"rotor", "k_thrust_N_per_rad2s2", 0, "a number from 1e-12 to 1000 N/(rad/s)^2", "1e-12", "1000", "1e-300", "1e300"},
    {"rotor", "k_drag_Nm_per_rad2s2", 0, "a number from 1e-15 to 1000 N m/(rad/s)^2", "1e-15", "1e3", "0", "1e4"},
    {"rotor", "k_friction_Nm_s_per_rad", 0, "a number from 0 to 1 N m s/rad", "0", "1", "-1e-9", "2"},
    {"rotor", "inertia_kgm2", 0, "a number from 0 to 1000 kg m^2", "0", "1000", "-1", "1e300"},
    {"rotor", "motor_time_constant_s", 0, "a number from 0 to 10 s", "0", "10", "-0.1", "1e6"},
    {"rotor", "speed_min_rad_s", 0, "a number from 0 to 100000 rad/s", "0", "100", "-1", "1e300"},
    {"rotor", "speed_max_rad_s", 0, "a number from 1 to 100000 rad/s", "200", "1e5", "0.5", "1e300"},
    {"rotor", "efficiency", 4, "a number from 0.01 to 1", "0.01", "1", "1e-300", "1.01"},
    {"drag", "linear_N_per_m2s2", 3, "a number from 0 to 10000 N/(m/s)^2", "0", "1e4", "-1", "1e300"},
    {"drag", "angular_Nm_per_rad2s2", 3, "a number from 0 to 10000 N m/(rad/s)^2", "0", "1e4", "-1", "1e300"},
    {"parts", "motor_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "propeller_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "esc_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "arm_mounts_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "tube_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "connectors_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "battery_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "electronics_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "wiring_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"parts", "battery_size_m", 3, "a number from 0.0001 to 100 m", "0.0001", "100", "1e-300", "1e300"},
    {"parts", "plate_offset_m", 3, "a number from -100 to 100 m", "-100", "100", "-1e300", "1e300"},
    {"latch", "mass_kg", 0, "a number from 0 to 10000 kg", "0", "1e4", "-1", "1e300"},
    {"tube", "outer_diameter_m", 0, "a number from 0.0001 to 1 m", "0.004", "1", "1e-300", "1e300"},
    {"tube", "inner_diameter_m", 0, "a number from 0 to 1 m", "0", "0.004", "-1", "1e300"},
    {"tube", "youngs_modulus_Pa", 0, "a number from 100000 to 1e13 Pa", "1e5", "1e13", "1e-300", "1e300"},
};

TEST(ScenarioLoader, EveryModuleKeyHasAPhysicalRange) {
  for (const RangeCase& c : kModuleRanges) {
    SCOPED_TRACE(c.key);
    const auto file = [&](const char* v) {
      std::string value = v;
      if (c.items > 0) {
        value = "[" + value;
        for (int i = 1; i < c.items; ++i) value += std::string(", ") + v;
        value += "]";
      }
      return kHead + "module:\n  " + c.section + ":\n    " + c.key + ": " + value + "\n";
    };
    // The place: the key's, or the first item's in a list.
    const std::string at = c.items == 0 ? fmt::format("x.yaml:4:5: module.{}.{}", c.section, c.key)
                                        : fmt::format("x.yaml:4:{}: module.{}.{}[0]", 5 + std::string(c.key).size() + 3,
                                                      c.section, c.key);
    EXPECT_EQ(error_of(file(c.too_small)), at + ": expected " + c.words + ", got " + c.too_small);
    EXPECT_EQ(error_of(file(c.too_large)), at + ": expected " + c.words + ", got " + c.too_large);
    EXPECT_EQ(error_of(file(c.lo)), "(no error)");
    EXPECT_EQ(error_of(file(c.hi)), "(no error)");
  }
}

TEST(ScenarioLoader, AModuleWeighsAtLeastATenthOfAGram) {
  const std::string none = "module:\n  parts: {motor_kg: 0, propeller_kg: 0, esc_kg: 0, arm_mounts_kg: 0, tube_kg: 0,"
                           " connectors_kg: 0, electronics_kg: 0, wiring_kg: 0, battery_kg: ";
  EXPECT_EQ(error_of(kHead + none + "1e-300}\n"),
            "x.yaml:3:3: module.parts: the module's parts weigh 1e-300 kg in total: a module weighs at least 0.0001 kg "
            "(0.1 g)");
  EXPECT_EQ(error_of(kHead + none + "0.0001}\n"), "(no error)");
}

TEST(ScenarioLoader, ModulesAtTheRangesCornersStayFiniteAndRegular) {
  // The extremes a file may give, together: every derived quantity of the body stays finite,
  // its mass and inertia positive, its allocation of full rank.
  const std::string small = "module:\n  geometry: {submodule_edge_m: 0.01, rotor_radial_m: 0.001, rotor_plane_gap_m: 0.001}\n"
                            "  rotor: {k_thrust_N_per_rad2s2: 1e-12, k_drag_Nm_per_rad2s2: 1e-15, efficiency: [0.01, 0.01, 0.01, 0.01]}\n"
                            "  parts: {motor_kg: 0, propeller_kg: 0, esc_kg: 0, arm_mounts_kg: 0, tube_kg: 0,"
                            " connectors_kg: 0, battery_kg: 0.0001, electronics_kg: 0, wiring_kg: 0,"
                            " battery_size_m: [0.0001, 0.0001, 0.0001]}\n  latch: {mass_kg: 0}\n";
  const std::string large = "module:\n  geometry: {submodule_edge_m: 100, rotor_radial_m: 100, rotor_plane_gap_m: 100}\n"
                            "  rotor: {k_thrust_N_per_rad2s2: 1000, k_drag_Nm_per_rad2s2: 1000, speed_max_rad_s: 1e5}\n"
                            "  parts: {motor_kg: 1e4, propeller_kg: 1e4, esc_kg: 1e4, arm_mounts_kg: 1e4, tube_kg: 1e4,"
                            " connectors_kg: 1e4, battery_kg: 1e4, electronics_kg: 1e4, wiring_kg: 1e4,"
                            " battery_size_m: [100, 100, 100], plate_offset_m: [100, -100, 100]}\n  latch: {mass_kg: 1e4}\n";
  for (const std::string& module : {small, large}) {
    for (const int level : {0, 6}) {
      SCOPED_TRACE(fmt::format("level {}: {}", level, module));
      // Level 6 and a 100 m module: 25.6 km across; its own default start is far up, in range.
      const Scenario s = parse_scenario(kHead + module + fmt::format("assembly: {{level: {}}}\n", level), "x.yaml");
      const engine::BodyModel b = engine::compile_body(s, s.initial[0]);
      EXPECT_TRUE(std::isfinite(b.mass_kg()) && b.mass_kg() > 0);
      EXPECT_TRUE(b.principal_moments_kgm2.allFinite());
      EXPECT_GT(b.principal_moments_kgm2.minCoeff(), 0.0);
      const assembly::Effectiveness e = assembly::effectiveness_matrix(
          b.rotors, b.mass_G.com_m, s.module.rotor.k_thrust_N_per_rad2s2, s.module.rotor.k_drag_Nm_per_rad2s2);
      EXPECT_TRUE(e.allFinite());
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(e);
      EXPECT_GT(svd.singularValues().minCoeff(), 0.0);
    }
  }
}

TEST(ScenarioLoader, InitialStatesAndPayloadsHavePhysicalRanges) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - position_m: [0, 0, 5001]\n"),
            "x.yaml:3:24: initial[0].position_m[2]: expected a number from -5000 to 5000 m, got 5001");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], velocity_m_s: [1e9, 0, 0]}\n"),
            "x.yaml:3:44: initial[0].velocity_m_s[0]: expected a number from -1000 to 1000 m/s, got 1e9");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], angular_velocity_rad_s: [0, 0, -1001]}\n"),
            "x.yaml:3:60: initial[0].angular_velocity_rad_s[2]: expected a number from -1000 to 1000 rad/s, got -1001");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], rpy_deg: [400, 0, 0]}\n"),
            "x.yaml:3:39: initial[0].rpy_deg[0]: expected a number from -360 to 360 degrees, got 400");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], waypoints: [{t_s: 1, position_m: [0, 1e300, 1]}]}\n"),
            "x.yaml:3:66: initial[0].waypoints[0].position_m[1]: expected a number from -5000 to 5000 m, got 1e300");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], waypoints: [{t_s: 1, yaw_deg: 1e300}]}\n"),
            "x.yaml:3:50: initial[0].waypoints[0].yaw_deg: expected a number from -36000 to 36000 degrees, got 1e300");
  EXPECT_EQ(error_of(kHead + "payloads:\n  - {name: a, mass_kg: 1e5, module: 0}\n"),
            "x.yaml:3:15: payloads[0].mass_kg: expected a number greater than 0 and at most 10000 kg, got 1e5");
  // The bounds themselves are taken.
  const Scenario s = parse_scenario(kHead + "initial:\n  - {position_m: [-5000, 5000, 5000], rpy_deg: [-360, 0, 360], "
                                            "velocity_m_s: [1e3, -1e3, 0], angular_velocity_rad_s: [-1e3, 0, 1e3]}\n"
                                            "payloads: [{name: a, mass_kg: 1e4, module: 0}]\n",
                                    "x.yaml");
  EXPECT_EQ(s.initial[0].position_m, (std::array<double, 3>{-5000.0, 5000.0, 5000.0}));
  EXPECT_EQ(s.payloads[0].mass_kg, 1e4);
}

// ---- where the bodies start ----

TEST(ScenarioLoader, ABodyUnderTheGroundIsRefused) {
  // It flew "ok" 5 m under the ground.
  EXPECT_EQ(error_of(kHead + "initial:\n  - position_m: [0, 0, -5]\n"),
            "x.yaml:3:5: initial[0]: starts 5.100 m into the ground: its lowest point is at z = -5.0998 m, and a body may "
            "start touching the ground (z = 0) but not more than 1 mm into it; raise position_m[2] by at least 5.099 m");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {first_module: 0, position_m: [0, 0, 0.05]}\n"),
            "x.yaml:3:23: initial[0]: starts 49.8 mm into the ground: its lowest point is at z = -0.0498 m, and a body may "
            "start touching the ground (z = 0) but not more than 1 mm into it; raise position_m[2] by at least 48.8 mm");
  // Upside down at 0.2 m, the apex is 0.1 m under the ground.
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 0.2], rpy_deg: [180, 0, 0]}\n").substr(0, 55),
            "x.yaml:3:6: initial[0]: starts 99.5 mm into the ground:");
  // Resting on it, or within 1 mm, is fine.
  const double rest = module_circumradius_m(0.24455) / 3.0;
  EXPECT_EQ(error_of(kHead + fmt::format("initial:\n  - position_m: [0, 0, {}]\n", rest)), "(no error)");
  EXPECT_EQ(error_of(kHead + fmt::format("initial:\n  - position_m: [0, 0, {}]\n", rest - 0.0009)), "(no error)");
  EXPECT_NE(error_of(kHead + fmt::format("initial:\n  - position_m: [0, 0, {}]\n", rest - 0.0011)), "(no error)");
}

TEST(ScenarioLoader, BodiesInsideEachOtherAreRefused) {
  // The later body is named, at its position_m, with the earlier one it is in.
  const std::string text = kHead + R"(assembly: {level: 1}
initial:
  - {first_module: 0, position_m: [0, 0, 1]}
  - {first_module: 1, position_m: [3, 0, 1]}
  - {first_module: 2, position_m: [-3, 0, 1]}
  - {first_module: 3, position_m: [-2.8, 0.1, 1.05]}
)";
  // (153.7 mm: Bullet's depth, which tests/engine/initial_contacts_test.cpp holds against the
  // separating-axis depth of the tetrahedra.)
  EXPECT_EQ(error_of(text), "x.yaml:7:23: initial[3]: starts 153.7 mm inside initial[2]: bodies may start touching (as in "
                            "their slots) but not more than 1 mm into each other");
  // Two bodies left where the default puts each: at the same place, at the second one's entry.
  EXPECT_EQ(error_of(kHead + "assembly: {level: 1}\ninitial:\n  - {first_module: 0, position_m: [5, 0, 1]}\n"
                             "  - {first_module: 1}\n  - {first_module: 2}\n  - {first_module: 3, position_m: [-5, 0, 1]}\n")
                .substr(0, 45),
            "x.yaml:6:5: initial[2]: starts 345.8 mm insid");  // one tetrahedron in another: its edge over sqrt(2)
}

TEST(ScenarioLoader, BodiesInTheirSlotsMayStartTouching) {
  // A 1-assembly as four Tetracopters exactly in their slots: each pair shares a port vertex.
  const double unit = module_circumradius_m(0.24455) / 2.0;  // the submodule circumradius, the lattice unit
  std::string text = kHead + "assembly: {level: 1}\ninitial:\n";
  for (int m = 0; m < 4; ++m) {
    const Eigen::Vector3d c = Eigen::Vector3d(0, 0, 2) + assembly::module_centre_lattice(assembly::ModuleId{m}, 1).position(unit);
    text += fmt::format("  - {{first_module: {}, position_m: [{}, {}, {}]}}\n", m, c.x(), c.y(), c.z());
  }
  EXPECT_EQ(error_of(text), "(no error)");
}

// ---- guidance and waypoints ----

TEST(ScenarioLoader, GuidanceAndWaypointsLoadIntoTheirFields) {
  const Scenario s = parse_scenario(kHead + R"(initial:
  - position_m: [1, 2, 3]
    rpy_deg: [0, 0, 45]
    guidance: attitude
    waypoints:
      - {t_s: 0, position_m: [4, 5, 6], yaw_deg: -30, rpy_deg: [10, -20.5, 90]}
      - t_s: 2.5
        rpy_deg: [-89.9, 89.9, 720]
)",
                                    "x.yaml");
  ASSERT_EQ(s.initial.size(), 1u);
  const InitialBody& b = s.initial[0];
  EXPECT_EQ(b.guidance, Guidance::Attitude);
  ASSERT_EQ(b.waypoints.size(), 2u);
  EXPECT_EQ(b.waypoints[0], (Waypoint{0.0, {4.0, 5.0, 6.0}, -30.0, {10.0, -20.5, 90.0}}));
  EXPECT_EQ(b.waypoints[1], (Waypoint{2.5, {1.0, 2.0, 3.0}, 45.0, {-89.9, 89.9, 720.0}}));  // position, yaw: the body's
}

TEST(ScenarioLoader, WaypointDefaultsComeFromTheBody) {
  const Scenario s = parse_scenario(kHead + R"(assembly: {level: 1}
initial:
  - {first_module: 0, position_m: [1, -2, 3], rpy_deg: [5, -6, 30], waypoints: [{t_s: 1}, {t_s: 2, position_m: [0, 0, 2]}, {t_s: 3, yaw_deg: 10}]}
  - {first_module: 1, position_m: [3, 0, 1], waypoints: []}
  - {first_module: 2, position_m: [-3, 0, 1], guidance: position}
  - {first_module: 3, position_m: [0, 3, 1]}
)",
                                    "x.yaml");
  const InitialBody& b = s.initial[0];
  EXPECT_EQ(b.guidance, Guidance::Position);  // the default
  ASSERT_EQ(b.waypoints.size(), 3u);
  EXPECT_EQ(b.waypoints[0], (Waypoint{1.0, {1.0, -2.0, 3.0}, 30.0, {0.0, 0.0, 30.0}}));  // roll and pitch 0, not the body's
  EXPECT_EQ(b.waypoints[1], (Waypoint{2.0, {0.0, 0.0, 2.0}, 30.0, {0.0, 0.0, 30.0}}));
  EXPECT_EQ(b.waypoints[2], (Waypoint{3.0, {1.0, -2.0, 3.0}, 10.0, {0.0, 0.0, 30.0}}));  // rpy yaw: the body's, not yaw_deg
  EXPECT_TRUE(s.initial[1].waypoints.empty());
  EXPECT_EQ(s.initial[2].guidance, Guidance::Position);
  EXPECT_TRUE(s.initial[3].waypoints.empty());
  // The default body (no `initial`) has no waypoints either: it holds its start.
  EXPECT_TRUE(parse_scenario(kHead, "x.yaml").initial[0].waypoints.empty());
}

TEST(ScenarioLoader, WaypointTimesIncreaseStrictly) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints:\n      - {t_s: 2}\n      - {t_s: 1.5}\n"),
            "x.yaml:5:10: initial[0].waypoints[1].t_s: expected a time after the previous waypoint's 2 s, got 1.5");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints:\n      - t_s: 0\n      - t_s: 0.25\n      - t_s: 0.25\n"),
            "x.yaml:6:9: initial[0].waypoints[2].t_s: expected a time after the previous waypoint's 0.25 s, got 0.25");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: -1}]\n"),
            "x.yaml:3:18: initial[0].waypoints[0].t_s: expected a non-negative number, got -1");
}

TEST(ScenarioLoader, WaypointValuesOfTheWrongType) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: soon}]\n"),
            "x.yaml:3:18: initial[0].waypoints[0].t_s: expected a non-negative number, got \"soon\"");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: \"1\"}]\n"),
            "x.yaml:3:18: initial[0].waypoints[0].t_s: expected a non-negative number, got \"1\" "
            "(a quoted string: write the number without quotes)");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, position_m: [1, 2]}]\n"),
            "x.yaml:3:26: initial[0].waypoints[0].position_m: expected a list of 3 numbers, got 2 items");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, yaw_deg: [90]}]\n"),
            "x.yaml:3:26: initial[0].waypoints[0].yaw_deg: expected a number from -36000 to 36000 degrees, got a list");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, rpy_deg: [0, 0, north]}]\n"),
            "x.yaml:3:42: initial[0].waypoints[0].rpy_deg[2]: expected a number from -36000 to 36000 degrees, got \"north\"");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: {t_s: 1}\n"),
            "x.yaml:3:5: initial[0].waypoints: expected a list, got a map");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [3]\n"),
            "x.yaml:3:17: initial[0].waypoints[0]: expected a map, got 3");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints:\n      - position_m: [0, 0, 1]\n"),
            "x.yaml:4:9: initial[0].waypoints[0].t_s: required key is missing");
}

TEST(ScenarioLoader, WaypointRollAndPitchWithinNinetyDegrees) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, rpy_deg: [90, 0, 0]}]\n"),
            "x.yaml:3:36: initial[0].waypoints[0].rpy_deg[0]: expected a number greater than -90 and less than 90, got 90");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, rpy_deg: [0, -95, 0]}]\n"),
            "x.yaml:3:39: initial[0].waypoints[0].rpy_deg[1]: expected a number greater than -90 and less than 90, got -95");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, rpy_deg: [0, 0]}]\n"),
            "x.yaml:3:26: initial[0].waypoints[0].rpy_deg: expected a list of 3 numbers, got 2 items");
}

TEST(ScenarioLoader, UnknownKeyInsideAWaypoint) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints:\n      - t_s: 1\n        yaw_dg: 90\n"),
            "x.yaml:5:9: initial[0].waypoints[0]: unknown key \"yaw_dg\"; did you mean \"yaw_deg\"?");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, position: [0, 0, 1]}]\n"),
            "x.yaml:3:26: initial[0].waypoints[0]: unknown key \"position\"; did you mean \"position_m\"?");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: 1, speed_m_s: 2}]\n"),
            "x.yaml:3:26: initial[0].waypoints[0]: unknown key \"speed_m_s\"");
  // The misspelling comes first, before the bad time it sits beside and the missing t_s it may be.
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{t_s: -1, yaw_dg: 3}]\n"),
            "x.yaml:3:27: initial[0].waypoints[0]: unknown key \"yaw_dg\"; did you mean \"yaw_deg\"?");
  EXPECT_EQ(error_of(kHead + "initial:\n  - waypoints: [{ts: 1}]\n"),
            "x.yaml:3:18: initial[0].waypoints[0]: unknown key \"ts\"");  // too short for a guess
  // And a body's misspelt key before its waypoints' errors.
  EXPECT_EQ(error_of(kHead + "initial:\n  - guidence: attitude\n    waypoints: [{t_s: -1}]\n"),
            "x.yaml:3:5: initial[0]: unknown key \"guidence\"; did you mean \"guidance\"?");
}

TEST(ScenarioLoader, GuidanceIsPositionOrAttitude) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - guidance: altitude\n"),
            "x.yaml:3:5: initial[0].guidance: expected one of position, attitude, got \"altitude\"");
  EXPECT_EQ(error_of(kHead + "initial:\n  - guidance: 1\n"),
            "x.yaml:3:5: initial[0].guidance: expected one of position, attitude, got 1");
}

TEST(ScenarioLoader, PathIsStepsLinearSmoothOrSpline) {
  const Scenario s = parse_scenario(kHead + R"(assembly: {level: 1}
initial:
  - {first_module: 0, path: linear, waypoints: [{t_s: 5, position_m: [0.5, 0, 1]}]}
  - {first_module: 1, position_m: [3, 0, 1], path: steps}
  - {first_module: 2, position_m: [-3, 0, 1], guidance: attitude, path: linear}
  - {first_module: 3, position_m: [0, 3, 1], path: smooth}
)",
                                    "x.yaml");
  EXPECT_EQ(s.initial[0].path, Path::Linear);
  EXPECT_EQ(s.initial[1].path, Path::Steps);
  EXPECT_EQ(s.initial[2].path, Path::Linear);
  EXPECT_EQ(s.initial[2].guidance, Guidance::Attitude);
  EXPECT_EQ(s.initial[3].path, Path::Smooth);
  EXPECT_EQ(parse_scenario(kHead, "x.yaml").initial[0].path, Path::Steps);  // the default
  EXPECT_EQ(parse_scenario(kHead + "initial:\n  - path: spline\n", "x.yaml").initial[0].path, Path::Spline);
  EXPECT_EQ(error_of(kHead + "initial:\n  - path: splines\n"),
            "x.yaml:3:5: initial[0].path: expected one of steps, linear, smooth, spline, got \"splines\"");
  EXPECT_EQ(error_of(kHead + "initial:\n  - path: Linear\n"),
            "x.yaml:3:5: initial[0].path: expected one of steps, linear, smooth, spline, got \"Linear\"");
  EXPECT_EQ(error_of(kHead + "initial:\n  - {position_m: [0, 0, 1], path: [linear]}\n"),
            "x.yaml:3:29: initial[0].path: expected one of steps, linear, smooth, spline, got a list");
  // A spline flies positions: not with attitude guidance.
  EXPECT_EQ(error_of(kHead + "initial:\n  - {guidance: attitude,\n     path: spline}\n"),
            "x.yaml:4:6: initial[0].path: a spline path flies positions and yaw: it needs `guidance: position`");
  EXPECT_EQ(error_of(kHead + "initial:\n  - pth: linear\n"),
            "x.yaml:3:5: initial[0]: unknown key \"pth\"; did you mean \"path\"?");
}

// ---- controller ----

TEST(ScenarioLoader, ControllerDefaultsAreTheStructs) {
  const Scenario s = parse_scenario(kHead, "x.yaml");
  EXPECT_EQ(s.controller, ControllerSpec{});
  EXPECT_EQ(s.controller.type, ControllerType::Pid);
  EXPECT_EQ(s.controller.pid.max_tilt_deg, 30.0);
  EXPECT_EQ(parse_scenario(kHead + "controller: {}\n", "x.yaml").controller, ControllerSpec{});
  EXPECT_EQ(parse_scenario(kHead + "controller: {pid: {}}\n", "x.yaml").controller, ControllerSpec{});
}

TEST(ScenarioLoader, ControllerValuesLoadIntoTheirFields) {
  const Scenario s = parse_scenario(kHead + R"(controller:
  type: lqr
  pid:
    position_kp_per_s2: 1.5
    position_kd_per_s: 2.25
    position_ki_per_s3: 0
    max_tilt_deg: 89.5
    attitude_kp_per_s: 6
    yaw_kp_per_s: 2
    max_rate_rad_s: 4.5
    rate_kp_per_s: 30
    rate_ki_per_s2: 0
)",
                                    "x.yaml");
  EXPECT_EQ(s.controller.type, ControllerType::Lqr);
  EXPECT_EQ(s.controller.pid, (PidSpec{1.5, 2.25, 0.0, 89.5, 6.0, 2.0, 4.5, 30.0, 0.0}));
  const Scenario partial = parse_scenario(kHead + "controller: {pid: {yaw_kp_per_s: 1}}\n", "x.yaml");
  PidSpec expected;
  expected.yaw_kp_per_s = 1.0;
  EXPECT_EQ(partial.controller.pid, expected);
  EXPECT_EQ(partial.controller.type, ControllerType::Pid);
}

TEST(ScenarioLoader, ControllerTypeIsPidOrLqr) {
  EXPECT_EQ(error_of(kHead + "controller:\n  type: mpc\n"), "x.yaml:3:3: controller.type: expected one of pid, lqr, got \"mpc\"");
  EXPECT_EQ(error_of(kHead + "controller:\n  type: PID\n"), "x.yaml:3:3: controller.type: expected one of pid, lqr, got \"PID\"");
}

TEST(ScenarioLoader, ControllerGainRanges) {
  EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    max_tilt_deg: 95\n"),
            "x.yaml:4:5: controller.pid.max_tilt_deg: expected a number greater than 0 and less than 90, got 95");
  EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    max_tilt_deg: 90\n"),
            "x.yaml:4:5: controller.pid.max_tilt_deg: expected a number greater than 0 and less than 90, got 90");
  EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    max_tilt_deg: 0\n"),
            "x.yaml:4:5: controller.pid.max_tilt_deg: expected a number greater than 0 and less than 90, got 0");
  EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    max_tilt_deg: steep\n"),
            "x.yaml:4:5: controller.pid.max_tilt_deg: expected a number greater than 0 and less than 90, got \"steep\"");
  for (const char* key : {"position_kp_per_s2", "position_kd_per_s", "attitude_kp_per_s", "yaw_kp_per_s",
                          "max_rate_rad_s", "rate_kp_per_s"}) {
    SCOPED_TRACE(key);
    EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    " + key + ": 0\n"),
              std::string("x.yaml:4:5: controller.pid.") + key + ": expected a positive number, got 0");
  }
  for (const char* key : {"position_ki_per_s3", "rate_ki_per_s2"}) {
    SCOPED_TRACE(key);
    EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    " + key + ": -0.1\n"),
              std::string("x.yaml:4:5: controller.pid.") + key + ": expected a non-negative number, got -0.1");
  }
  EXPECT_EQ(error_of(kHead + "controller:\n  pid: {rate_kp_per_s: [25]}\n"),
            "x.yaml:3:9: controller.pid.rate_kp_per_s: expected a positive number, got a list");
}

TEST(ScenarioLoader, ControllerUnknownKeysAndShapes) {
  EXPECT_EQ(error_of(kHead + "controller:\n  pid:\n    max_tilt: 20\n"),
            "x.yaml:4:5: controller.pid: unknown key \"max_tilt\"; did you mean \"max_tilt_deg\"?");
  EXPECT_EQ(error_of(kHead + "controller: pid\n"), "x.yaml:2:1: controller: expected a map, got \"pid\"");
  EXPECT_EQ(error_of(kHead + "controller:\n  pid: [1]\n"), "x.yaml:3:3: controller.pid: expected a map, got a list");
  EXPECT_EQ(error_of(kHead + "controler: {type: pid}\n"), "x.yaml:2:1: unknown key \"controler\"; did you mean \"controller\"?");
}

TEST(ScenarioLoader, LqrWeightsLoadIntoTheirFields) {
  EXPECT_EQ(parse_scenario(kHead + "controller: {lqr: {}}\n", "x.yaml").controller, ControllerSpec{});
  const Scenario s = parse_scenario(kHead + R"(controller:
  type: lqr
  lqr:
    position_m: 0.05
    velocity_m_s: 0.2
    tilt_deg: 2.5
    yaw_deg: 10
    rate_deg_s: 40
    thrust_fraction: 0.25
    torque_fraction: 1e-1
)",
                                    "x.yaml");
  EXPECT_EQ(s.controller.type, ControllerType::Lqr);
  EXPECT_EQ(s.controller.lqr, (LqrSpec{0.05, 0.2, 2.5, 10.0, 40.0, 0.25, 0.1}));
  EXPECT_EQ(s.controller.pid, PidSpec{});
  // One key changes one field; the others keep their defaults, whatever the controller type.
  const Scenario partial = parse_scenario(kHead + "controller: {lqr: {tilt_deg: 3}}\n", "x.yaml");
  LqrSpec expected;
  expected.tilt_deg = 3.0;
  EXPECT_EQ(partial.controller.lqr, expected);
  EXPECT_EQ(partial.controller.type, ControllerType::Pid);
}

TEST(ScenarioLoader, LqrWeightsArePositiveNumbers) {
  for (const char* key : {"position_m", "velocity_m_s", "tilt_deg", "yaw_deg", "rate_deg_s", "thrust_fraction",
                          "torque_fraction"}) {
    SCOPED_TRACE(key);
    const std::string at = std::string("x.yaml:4:5: controller.lqr.") + key;
    EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    " + key + ": 0\n"), at + ": expected a positive number, got 0");
    EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    " + key + ": -0.5\n"),
              at + ": expected a positive number, got -0.5");
    EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    " + key + ": small\n"),
              at + ": expected a positive number, got \"small\"");
    EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    " + key + ": \"0.1\"\n"),
              at + ": expected a positive number, got \"0.1\" (a quoted string: write the number without quotes)");
  }
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr: {yaw_deg: [5]}\n"),
            "x.yaml:3:9: controller.lqr.yaw_deg: expected a positive number, got a list");
  EXPECT_EQ(error_of(kHead + "controller:\n  type: lqr\n  lqr:\n    rate_deg_s: .inf\n"),
            "x.yaml:5:5: controller.lqr.rate_deg_s: expected a positive number, got .inf (numbers must be finite)");
}

// Weights that leave no stabilising LQR for a body (sizes 1e6 apart) fail at load, at the
// controller section, naming the body; the same weights under the PID are not looked at.
TEST(ScenarioLoader, LqrWeightsWithoutAStabilisingGainAreAnErrorAtTheController) {
  const std::string lqr = "controller:\n  type: lqr\n  lqr: {position_m: 1000, velocity_m_s: 0.001}\n";
  const std::string error = error_of(kHead + lqr);
  EXPECT_EQ(error.rfind("x.yaml:2:1: controller: the LQR weights give no stabilising gain for initial[0] (solve_care: ", 0), 0u)
      << error;
  EXPECT_NE(error.find("bring the controller.lqr sizes closer together"), std::string::npos) << error;
  EXPECT_NO_THROW(parse_scenario(kHead + "controller:\n  lqr: {position_m: 1000, velocity_m_s: 0.001}\n", "x.yaml"));
  EXPECT_NO_THROW(parse_scenario(kHead + "controller:\n  type: lqr\n  lqr: {position_m: 1, velocity_m_s: 0.01}\n", "x.yaml"));
}

TEST(ScenarioLoader, LqrUnknownKeysAndShapes) {
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    tilt: 5\n"),
            "x.yaml:4:5: controller.lqr: unknown key \"tilt\"; did you mean \"tilt_deg\"?");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    position: 0.1\n"),
            "x.yaml:4:5: controller.lqr: unknown key \"position\"; did you mean \"position_m\"?");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    torque_fractoin: 0.5\n"),
            "x.yaml:4:5: controller.lqr: unknown key \"torque_fractoin\"; did you mean \"torque_fraction\"?");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr: {q: 1}\n"), "x.yaml:3:9: controller.lqr: unknown key \"q\"");
  // A pid gain under lqr (or the other way round) is unknown there.
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr:\n    max_tilt_deg: 20\n"),
            "x.yaml:4:5: controller.lqr: unknown key \"max_tilt_deg\"");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr: [1]\n"), "x.yaml:3:3: controller.lqr: expected a map, got a list");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr: 0.1\n"), "x.yaml:3:3: controller.lqr: expected a map, got 0.1");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqe: {}\n"),
            "x.yaml:3:3: controller: unknown key \"lqe\"; did you mean \"lqr\"?");
  EXPECT_EQ(error_of(kHead + "controller:\n  lqr: {tilt_deg: 5, tilt_deg: 6}\n"),
            "x.yaml:3:22: controller.lqr.tilt_deg: duplicate key \"tilt_deg\" (first at line 3)");
}

TEST(ScenarioLoader, LqrKeysReachTheSimulationsController) {
  // From the file to the gain: the Q and R that the body's LQR was designed with.
  const std::string file = kHead + "assembly: {level: 1}\ninitial: [{level: 1, position_m: [0, 0, 2]}]\n"
                                   "sim: {duration_s: 0.01}\ncontroller:\n  type: lqr\n";
  const engine::Simulation plain(parse_scenario(file, "x.yaml"));
  const engine::Simulation tuned(parse_scenario(file + "  lqr: {position_m: 0.05, torque_fraction: 0.25}\n", "x.yaml"));
  ASSERT_TRUE(plain.body(0).lqr && tuned.body(0).lqr);
  const engine::LqrDesign& a = plain.body(0).lqr->design();
  const engine::LqrDesign& b = tuned.body(0).lqr->design();
  EXPECT_DOUBLE_EQ(a.Q(0, 0), 1.0 / (0.1 * 0.1));
  EXPECT_DOUBLE_EQ(b.Q(0, 0), 1.0 / (0.05 * 0.05));
  EXPECT_DOUBLE_EQ(b.R(1, 1) / a.R(1, 1), 4.0);  // (0.5 / 0.25)^2
  EXPECT_EQ(b.Q(6, 6), a.Q(6, 6));                 // velocity: the default in both
  EXPECT_NE(b.K, a.K);
}

// ---- docking ----

const char* const kDockingKeys[] = {"capture_gap_m",      "capture_lateral_m",     "capture_attitude_deg",
                                    "capture_closing_speed_m_s", "capture_rate_deg_s", "pull_force_N",
                                    "pull_torque_Nm",     "pull_frequency_rad_s",  "pull_damping_ratio",
                                    "latch_gap_m",        "latch_attitude_deg",    "latch_speed_m_s",
                                    "latch_hold_s",       "capture_timeout_s",     "release_gap_m",
                                    "standoff_m", "approach_speed_m_s"};

TEST(ScenarioLoader, DockingDefaultsAreTheStruct) {
  const Scenario s = parse_scenario(kHead, "x.yaml");
  EXPECT_EQ(s.docking, DockingSpec{});
  EXPECT_EQ(parse_scenario(kHead + "docking: {}\n", "x.yaml").docking, DockingSpec{});
  // The issue's thresholds.
  EXPECT_EQ(s.docking.capture_gap_m, 0.03);
  EXPECT_EQ(s.docking.capture_lateral_m, 0.03);
  EXPECT_EQ(s.docking.capture_attitude_deg, 5.0);
  EXPECT_EQ(s.docking.capture_closing_speed_m_s, 0.15);
  EXPECT_EQ(s.docking.capture_rate_deg_s, 10.0);
  EXPECT_EQ(s.docking.pull_force_N, 2.0);
  EXPECT_EQ(s.docking.pull_torque_Nm, 0.1);
  EXPECT_EQ(s.docking.pull_frequency_rad_s, 4.0);
  EXPECT_EQ(s.docking.pull_damping_ratio, 1.0);
  EXPECT_EQ(s.docking.latch_gap_m, 0.005);
  EXPECT_EQ(s.docking.latch_attitude_deg, 0.5);
  EXPECT_EQ(s.docking.latch_speed_m_s, 0.05);
  EXPECT_EQ(s.docking.latch_hold_s, 0.1);
  EXPECT_EQ(s.docking.capture_timeout_s, 3.0);
  EXPECT_EQ(s.docking.release_gap_m, 0.05);
  EXPECT_EQ(s.docking.standoff_m, 0.5);
}

TEST(ScenarioLoader, DockingValuesLoadIntoTheirFields) {
  const Scenario s = parse_scenario(kHead + R"(docking:
  capture_gap_m: 0.04
  capture_lateral_m: 0.025
  capture_attitude_deg: 6
  capture_closing_speed_m_s: 0.2
  capture_rate_deg_s: 12.5
  pull_force_N: 3
  pull_torque_Nm: 0.2
  pull_frequency_rad_s: 2.5
  pull_damping_ratio: 1.2
  latch_gap_m: 0.004
  latch_attitude_deg: 0.25
  latch_speed_m_s: 0.03
  latch_hold_s: 0.2
  capture_timeout_s: 5
  release_gap_m: 0.08
  standoff_m: 1e0
)",
                                    "x.yaml");
  EXPECT_EQ(s.docking, (DockingSpec{0.04, 0.025, 6.0, 0.2, 12.5, 3.0, 0.2, 2.5, 1.2, 0.004, 0.25, 0.03, 0.2, 5.0,
                                    0.08, 1.0}));
  // One key changes one field.
  const Scenario partial = parse_scenario(kHead + "docking: {latch_hold_s: 0.25}\n", "x.yaml");
  DockingSpec expected;
  expected.latch_hold_s = 0.25;
  EXPECT_EQ(partial.docking, expected);
}

TEST(ScenarioLoader, DockingPullIsAConstraintOrTheWrench) {
  EXPECT_EQ(parse_scenario(kHead, "x.yaml").docking.pull, PullModel::Constraint);
  EXPECT_EQ(parse_scenario(kHead + "docking: {pull: constraint}\n", "x.yaml").docking.pull, PullModel::Constraint);
  const Scenario wrench = parse_scenario(kHead + "docking:\n  pull: wrench\n  pull_force_N: 3\n", "x.yaml");
  EXPECT_EQ(wrench.docking.pull, PullModel::Wrench);
  EXPECT_EQ(wrench.docking.pull_force_N, 3.0);
  EXPECT_EQ(error_of(kHead + "docking:\n  pull: spring\n"),
            "x.yaml:3:3: docking.pull: expected one of constraint, wrench, got \"spring\"");
  EXPECT_EQ(error_of(kHead + "docking: {pull: 2}\n"), "x.yaml:2:11: docking.pull: expected one of constraint, wrench, got 2");
  EXPECT_EQ(error_of(kHead + "docking: {pull: [wrench]}\n"),
            "x.yaml:2:11: docking.pull: expected one of constraint, wrench, got a list");
}

TEST(ScenarioLoader, DockingThresholdsArePositiveNumbers) {
  for (const char* key : kDockingKeys) {
    SCOPED_TRACE(key);
    const std::string at = std::string("x.yaml:3:3: docking.") + key;
    EXPECT_EQ(error_of(kHead + "docking:\n  " + key + ": 0\n"), at + ": expected a positive number, got 0");
    EXPECT_EQ(error_of(kHead + "docking:\n  " + key + ": -1\n"), at + ": expected a positive number, got -1");
    EXPECT_EQ(error_of(kHead + "docking:\n  " + key + ": near\n"), at + ": expected a positive number, got \"near\"");
    EXPECT_EQ(error_of(kHead + "docking:\n  " + key + ": \"0.1\"\n"),
              at + ": expected a positive number, got \"0.1\" (a quoted string: write the number without quotes)");
    EXPECT_EQ(error_of(kHead + "docking:\n  " + key + ": .nan\n"),
              at + ": expected a positive number, got .nan (numbers must be finite)");
  }
  EXPECT_EQ(error_of(kHead + "docking: {pull_force_N: [2]}\n"),
            "x.yaml:2:11: docking.pull_force_N: expected a positive number, got a list");
}

TEST(ScenarioLoader, DockingEnvelopesAreNested) {
  // The latch gate inside the capture envelope.
  EXPECT_EQ(error_of(kHead + "docking:\n  latch_gap_m: 0.03\n"),
            "x.yaml:3:3: docking.latch_gap_m: expected a number less than capture_gap_m (0.03), got 0.03");
  EXPECT_EQ(error_of(kHead + "docking:\n  capture_gap_m: 0.004\n"),
            "x.yaml:3:3: docking.capture_gap_m: expected a number greater than latch_gap_m (0.005), got 0.004");
  EXPECT_EQ(error_of(kHead + "docking:\n  latch_attitude_deg: 6\n"),
            "x.yaml:3:3: docking.latch_attitude_deg: expected a number less than capture_attitude_deg (5), got 6");
  EXPECT_EQ(error_of(kHead + "docking:\n  capture_attitude_deg: 0.5\n"),
            "x.yaml:3:3: docking.capture_attitude_deg: expected a number greater than latch_attitude_deg (0.5), got 0.5");
  // The capture envelope inside the release gap, and the stand-off beyond it.
  EXPECT_EQ(error_of(kHead + "docking:\n  capture_gap_m: 0.06\n"),
            "x.yaml:3:3: docking.capture_gap_m: expected a number less than release_gap_m (0.05), got 0.06");
  EXPECT_EQ(error_of(kHead + "docking:\n  release_gap_m: 0.02\n"),
            "x.yaml:3:3: docking.release_gap_m: expected a number greater than capture_gap_m (0.03), got 0.02");
  EXPECT_EQ(error_of(kHead + "docking:\n  release_gap_m: 0.6\n"),
            "x.yaml:3:3: docking.release_gap_m: expected a number less than standoff_m (0.5), got 0.6");
  EXPECT_EQ(error_of(kHead + "docking:\n  standoff_m: 0.05\n"),
            "x.yaml:3:3: docking.standoff_m: expected a number greater than release_gap_m (0.05), got 0.05");
  // Both written: the rule points at the one that should be the smaller.
  EXPECT_EQ(error_of(kHead + "docking:\n  capture_gap_m: 0.01\n  latch_gap_m: 0.02\n"),
            "x.yaml:4:3: docking.latch_gap_m: expected a number less than capture_gap_m (0.01), got 0.02");
  EXPECT_EQ(error_of(kHead + "docking: {release_gap_m: 0.1, capture_gap_m: 0.2}\n"),
            "x.yaml:2:31: docking.capture_gap_m: expected a number less than release_gap_m (0.1), got 0.2");
  // Moved together, they are fine.
  const Scenario s = parse_scenario(
      kHead + "docking: {latch_gap_m: 0.06, capture_gap_m: 0.1, release_gap_m: 0.2, standoff_m: 0.3}\n", "x.yaml");
  EXPECT_EQ(s.docking.capture_gap_m, 0.1);
}

TEST(ScenarioLoader, DockingUnknownKeysAndShapes) {
  EXPECT_EQ(error_of(kHead + "docking:\n  capture_gap: 0.02\n"),
            "x.yaml:3:3: docking: unknown key \"capture_gap\"; did you mean \"capture_gap_m\"?");
  EXPECT_EQ(error_of(kHead + "docking:\n  pull_force: 1\n"),
            "x.yaml:3:3: docking: unknown key \"pull_force\"; did you mean \"pull_force_N\"?");
  // A misspelt key comes before a rule it would have changed.
  EXPECT_EQ(error_of(kHead + "docking:\n  latch_gap_m: 0.04\n  captur_gap_m: 0.05\n"),
            "x.yaml:4:3: docking: unknown key \"captur_gap_m\"; did you mean \"capture_gap_m\"?");
  EXPECT_EQ(error_of(kHead + "docking: 1\n"), "x.yaml:2:1: docking: expected a map, got 1");
  EXPECT_EQ(error_of(kHead + "docking:\n  - capture_gap_m: 0.02\n"), "x.yaml:2:1: docking: expected a map, got a list");
  EXPECT_EQ(error_of(kHead + "dockng: {}\n"), "x.yaml:2:1: unknown key \"dockng\"; did you mean \"docking\"?");
  EXPECT_EQ(error_of(kHead + "docking: {latch_hold_s: 0.1, latch_hold_s: 0.2}\n"),
            "x.yaml:2:30: docking.latch_hold_s: duplicate key \"latch_hold_s\" (first at line 2)");
}

// ---- sim.rotor_commands ----

// A folder of its own for files, removed at the end of the test.
class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("ftasim_loader_csv_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = path_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string load_error(const fs::path& file) { return load_error(file.string()); }

TEST(ScenarioLoader, RotorCommandsRelativeToTheScenarioFolder) {
  TempDir dir;
  dir.write("cmds/open_loop.csv", "t,w0,w1,w2,w3\n0,100,200,300,400\n0.5,500,600,700,800.25\n");
  const fs::path file = dir.write("s.yaml", kHead + "sim:\n  duration_s: 1\n  rotor_commands: cmds/open_loop.csv\n");
  const Scenario s = load_scenario(file.string());
  const RotorCommandTable& table = s.sim.rotor_commands;
  EXPECT_EQ(table.file, "cmds/open_loop.csv");  // as written
  EXPECT_EQ(table.rotors, 4u);
  EXPECT_EQ(table.t_s, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(table.speed_rad_s, (std::vector<double>{100, 200, 300, 400, 500, 600, 700, 800.25}));
  EXPECT_FALSE(table.empty());
  EXPECT_TRUE(parse_scenario(kHead, "x.yaml").sim.rotor_commands.empty());  // none by default
}

TEST(ScenarioLoader, RotorCommandsAbsolutePathAndAssemblyRotorCount) {
  TempDir dir;
  std::string csv = "t";
  for (int r = 0; r < 16; ++r) csv += fmt::format(",m{}r{}", r / 4, r % 4 + 1);
  csv += "\n2";
  for (int r = 0; r < 16; ++r) csv += fmt::format(",{}", 100 * r);
  csv += "\n";
  const fs::path commands = dir.write("sixteen.csv", csv);
  const Scenario s = parse_scenario(kHead + "assembly: {level: 1}\nsim: {rotor_commands: " + commands.string() + "}\n",
                                    "elsewhere/x.yaml");
  EXPECT_EQ(s.sim.rotor_commands.file, commands.string());
  EXPECT_EQ(s.sim.rotor_commands.rotors, 16u);
  EXPECT_EQ(s.sim.rotor_commands.t_s, (std::vector<double>{2.0}));
  ASSERT_EQ(s.sim.rotor_commands.speed_rad_s.size(), 16u);
  EXPECT_EQ(s.sim.rotor_commands.speed_rad_s[15], 1500.0);
  // The same file for a level-0 assembly has 12 columns too many.
  EXPECT_EQ(error_of(kHead + "sim: {rotor_commands: " + commands.string() + "}\n"),
            commands.string() + ":1:23: expected 4 rotor columns after t for the level-0 assembly, got 16");
}

TEST(ScenarioLoader, RotorCommandsMissingFileIsReportedAtTheKey) {
  TempDir dir;
  const fs::path file = dir.write("s.yaml", kHead + "sim:\n  rotor_commands: none.csv\n");
  EXPECT_EQ(load_error(file), file.string() + ":3:3: sim.rotor_commands: cannot open file \"" +
                                  (dir.path() / "none.csv").string() + "\": No such file or directory");
  const fs::path folder = dir.write("t.yaml", kHead + "sim:\n  rotor_commands: .\n");
  EXPECT_EQ(load_error(folder), folder.string() + ":3:3: sim.rotor_commands: \"" + (dir.path() / ".").string() +
                                    "\" is a folder, not a file");
  const fs::path device = dir.write("u.yaml", kHead + "sim:\n  rotor_commands: /dev/zero\n");
  EXPECT_EQ(load_error(device), device.string() + ":3:3: sim.rotor_commands: \"/dev/zero\" is a character device, not a regular file");
}

TEST(ScenarioLoader, RotorCommandsKeyValues) {
  EXPECT_EQ(error_of(kHead + "sim: {rotor_commands: \"\"}\n"),
            "x.yaml:2:7: sim.rotor_commands: expected a non-empty string, got \"\"");
  EXPECT_EQ(error_of(kHead + "sim: {rotor_commands: [a.csv]}\n"),
            "x.yaml:2:7: sim.rotor_commands: expected a non-empty string, got a list");
  EXPECT_EQ(error_of(kHead + "sim: {rotor_command: a.csv}\n"),
            "x.yaml:2:7: sim: unknown key \"rotor_command\"; did you mean \"rotor_commands\"?");
}

TEST(ScenarioLoader, RotorCommandsErrorsNameTheCsv) {
  TempDir dir;
  dir.write("bad.csv", "# speeds\nt,a,b,c,d\n0,1,2,3,4\n1,1,2,x,4\n");
  const fs::path file = dir.write("s.yaml", kHead + "sim:\n  rotor_commands: bad.csv\n");
  EXPECT_EQ(load_error(file), (dir.path() / "bad.csv").string() + ":4:7: expected a non-negative rotor speed, got \"x\"");
  // Checked after the rest of sim: a misspelt key or bad rate comes first.
  const fs::path rates = dir.write("r.yaml", kHead + "sim:\n  rotor_commands: bad.csv\n  control_rate_hz: 300\n");
  EXPECT_EQ(load_error(rates), rates.string() +
                                   ":4:3: sim.control_rate_hz: expected a rate that divides physics_rate_hz (1000) a whole "
                                   "number of times, got 300");
}

}  // namespace
}  // namespace ftasim::scenario

namespace ftasim::scenario {
namespace {

// ---- faults ----

TEST(ScenarioLoaderFaults, EveryFormOfWhenWhichAndWhat) {
  const Scenario s = parse_scenario(kHead +
                                        "assembly: {level: 1}\n"
                                        "faults:\n"
                                        "  - {t_s: 2, rotors: [0, 5]}\n"
                                        "  - {from_s: 1, to_s: 3, module: 2, k: 3, mode: stuck, speed_rad_s: 400}\n"
                                        "  - {t_s: 4, module: 1, mode: degraded, factor: 0.7, detection: delayed, delay_s: 0.25}\n"
                                        "  - {t_s: 5, random: 3, mode: stuck, detection: never}\n",
                                    "f.yaml");
  ASSERT_EQ(s.faults.size(), 4u);
  FaultSpec a;
  a.t_s = 2.0;
  a.rotors = {0, 5};
  EXPECT_EQ(s.faults[0], a);
  FaultSpec b;
  b.random_time = true;
  b.from_s = 1.0;
  b.to_s = 3.0;
  b.pick = FaultPick::ModuleRotor;
  b.module = 2;
  b.k = 3;
  b.mode = FaultMode::Stuck;
  b.speed_rad_s = 400.0;
  EXPECT_EQ(s.faults[1], b);
  EXPECT_EQ(s.faults[1].armed_s(), 1.0);
  FaultSpec c;
  c.t_s = 4.0;
  c.pick = FaultPick::Module;
  c.module = 1;
  c.mode = FaultMode::Degraded;
  c.factor = 0.7;
  c.detection = FaultDetection::Delayed;
  c.delay_s = 0.25;
  EXPECT_EQ(s.faults[2], c);
  FaultSpec d;
  d.t_s = 5.0;
  d.pick = FaultPick::Random;
  d.random = 3;
  d.mode = FaultMode::Stuck;
  d.detection = FaultDetection::Never;
  EXPECT_EQ(s.faults[3], d);
  EXPECT_TRUE(parse_scenario(kHead, "n.yaml").faults.empty());
}

TEST(ScenarioLoaderFaults, EachBadEntryNamesItsKey) {
  const std::string head = kHead + "assembly: {level: 1}\nfaults:\n  - ";
  const auto bad = [&](const std::string& entry) { return error_of(head + entry + "\n"); };
  EXPECT_EQ(bad("{rotors: [0]}"), "x.yaml:4:5: faults[0].t_s: required key is missing");
  EXPECT_EQ(bad("{t_s: 1}"), "x.yaml:4:5: faults[0].rotors: required key is missing");
  EXPECT_EQ(bad("{t_s: 1, from_s: 2, to_s: 3, rotors: [0]}"),
            "x.yaml:4:14: faults[0].from_s: give either t_s or from_s and to_s, not both");
  EXPECT_EQ(bad("{from_s: 2, rotors: [0]}"), "x.yaml:4:5: faults[0].to_s: required key is missing");
  EXPECT_EQ(bad("{from_s: 2, to_s: 1, rotors: [0]}"),
            "x.yaml:4:17: faults[0].to_s: expected a time not before from_s (2 s), got 1");
  EXPECT_EQ(bad("{t_s: -1, rotors: [0]}"), "x.yaml:4:6: faults[0].t_s: expected a number from 0 to 1e9 s, got -1");
  EXPECT_EQ(bad("{t_s: 1, rotors: [16]}"),
            "x.yaml:4:23: faults[0].rotors[0]: expected an integer from 0 to 15 (a level-1 assembly has 16 rotors, 4 per "
            "module), got 16");
  EXPECT_EQ(bad("{t_s: 1, rotors: [3, 3]}"), "x.yaml:4:26: faults[0].rotors[1]: rotor 3 is listed twice");
  EXPECT_EQ(bad("{t_s: 1, rotors: []}"), "x.yaml:4:14: faults[0].rotors: expected a list of at least one rotor index, got an empty list");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], module: 1}"),
            "x.yaml:4:27: faults[0].module: give one of rotors, module (with k for one of its rotors) and random");
  EXPECT_EQ(bad("{t_s: 1, k: 2}"), "x.yaml:4:14: faults[0].k: k picks a rotor of `module`: give module too");
  EXPECT_EQ(bad("{t_s: 1, module: 1, k: 4}"), "x.yaml:4:25: faults[0].k: expected an integer from 0 to 3 (a module has rotors 0..3), got 4");
  EXPECT_EQ(bad("{t_s: 1, random: 0}"),
            "x.yaml:4:14: faults[0].random: expected an integer from 1 to 16 (a level-1 assembly has 16 rotors, 4 per module), got 0");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], mode: broken}").substr(0, 42), "x.yaml:4:27: faults[0].mode: expected one ");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], speed_rad_s: 300}"), "x.yaml:4:27: faults[0].speed_rad_s: speed_rad_s is for mode: stuck");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], mode: stuck, speed_rad_s: 5000}"),
            "x.yaml:4:40: faults[0].speed_rad_s: expected a number from 0 to 2930 rad/s (module.rotor.speed_max_rad_s), got 5000");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], factor: 0.5}"), "x.yaml:4:27: faults[0].factor: factor is for mode: degraded");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], mode: degraded, factor: 1}"),
            "x.yaml:4:43: faults[0].factor: expected a number greater than 0 and less than 1, got 1");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], detection: delayed}"), "x.yaml:4:5: faults[0].delay_s: required key is missing");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], delay_s: 1}"), "x.yaml:4:27: faults[0].delay_s: delay_s is for detection: delayed");
  EXPECT_EQ(bad("{t_s: 1, rotors: [0], detection: delayed, delay_s: 0}"),
            "x.yaml:4:47: faults[0].delay_s: expected a number greater than 0 and at most 1e6 s, got 0");
  EXPECT_EQ(bad("{t_s: 1, rotor: [0]}"), "x.yaml:4:14: faults[0]: unknown key \"rotor\"; did you mean \"rotors\"?");
}

}  // namespace
}  // namespace ftasim::scenario

namespace ftasim::scenario {
namespace {

// ---- self-assembly: assembly.goal, first_module: free, planning ----

const std::string kGoal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [1, 2, 3], yaw_deg: 30}}\n";
const std::string kFour =
    "initial:\n"
    "  - {first_module: free, on_ground: true, position_m: [-2, -2]}\n"
    "  - {first_module: free, on_ground: true, position_m: [2, -2]}\n"
    "  - {first_module: 2, on_ground: true, position_m: [2, 2]}\n"
    "  - {first_module: free, position_m: [-2, 2, 1.5]}\n";

TEST(ScenarioLoader, AGoalMakesASelfAssemblyOfFreeModules) {
  const Scenario s = parse_scenario(kGoal + kFour + "planning: {planner: rrtstar, iterations: 500, clearance_m: 0.2, "
                                                    "max_speed_m_s: 1.5, max_acceleration_m_s2: 0.8, standoff_m: 0.6, "
                                                    "approach_speed_m_s: 0.08}\n",
                                    "x.yaml");
  ASSERT_TRUE(s.assembly.goal.has_value());
  EXPECT_EQ(s.assembly.goal->position_m, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(s.assembly.goal->yaw_deg, 30.0);
  ASSERT_EQ(s.initial.size(), 4u);
  EXPECT_TRUE(s.initial[0].free_slot);
  EXPECT_FALSE(s.initial[2].free_slot);
  EXPECT_EQ(s.initial[2].first_module, 2);
  EXPECT_TRUE(s.initial[3].free_slot);
  EXPECT_EQ(s.planning.planner, Planner::RrtStar);
  EXPECT_EQ(s.planning.iterations, 500);
  EXPECT_EQ(s.planning.clearance_m, 0.2);
  EXPECT_EQ(s.planning.max_speed_m_s, 1.5);
  EXPECT_EQ(s.planning.max_acceleration_m_s2, 0.8);
  EXPECT_EQ(s.planning.standoff_m, 0.6);
  EXPECT_EQ(s.planning.approach_speed_m_s, 0.08);
  // The defaults, and more modules than the target needs (spares) are allowed.
  const Scenario d = parse_scenario(kGoal + kFour + "  - {first_module: free, position_m: [0, 5, 1.5]}\n", "x.yaml");
  EXPECT_EQ(d.initial.size(), 5u);
  EXPECT_EQ(d.planning, PlanningSpec{});
  EXPECT_FALSE(d.planning.standoff_m.has_value());
}

TEST(ScenarioLoader, SelfAssemblyRulesNameTheKey) {
  EXPECT_EQ(error_of(kHead + "initial:\n  - {first_module: free}\n"),
            "x.yaml:3:6: initial[0].first_module: `free` needs assembly.goal: the planner assigns the slots of a self-assembly");
  EXPECT_EQ(error_of(kHead + "assembly: {goal: {position_m: [0, 0, 3]}}\n"),
            "x.yaml:2:12: assembly.goal: a self-assembly needs a target of level 1 or more (assembly.level)");
  EXPECT_EQ(error_of(kGoal), "x.yaml:1:1: initial: a self-assembly (assembly.goal) lists its modules in `initial` or draws them by `scatter`");
  EXPECT_EQ(error_of(kGoal + "initial:\n  - {first_module: free}\n  - {first_module: free, position_m: [2, 0, 1]}\n"),
            "x.yaml:3:1: initial: a level-1 self-assembly needs at least 4 modules, 2 listed");
  EXPECT_EQ(error_of(kGoal + "initial:\n  - {level: 1}\n"),
            "x.yaml:4:6: initial[0].level: expected 0 (a self-assembly's modules start apart: level 0), got 1");
  EXPECT_EQ(error_of(kGoal + kFour + "  - {first_module: free, position_m: [0, 5, 1.5], waypoints: [{t_s: 1}]}\n"),
            "x.yaml:8:51: initial[4].waypoints: a module the planner flies (first_module: free) has no waypoints of its own");
  EXPECT_EQ(error_of(kHead + "planning: {iterations: 10}\n"),
            "x.yaml:2:1: planning: the planner's settings need assembly.goal (a self-assembly)");
  EXPECT_EQ(error_of(kGoal + kFour + "planning: {planner: bitstar}\n"),
            "x.yaml:8:12: planning.planner: expected one of rrtconnect, rrtstar, got \"bitstar\"");
  EXPECT_EQ(error_of(kGoal + kFour + "planning: {iterations: 0}\n"),
            "x.yaml:8:12: planning.iterations: expected an integer from 1 to 10000000 (OMPL iterations per query), got 0");
  EXPECT_EQ(error_of(kGoal + kFour + "planning: {approach_speed_m_s: 0.2}\n"),
            "x.yaml:8:12: planning.approach_speed_m_s: expected a speed below docking.capture_closing_speed_m_s (0.15 m/s), got 0.2");
  EXPECT_EQ(error_of(kGoal + kFour + "planning: {clerance_m: 0.2}\n"),
            "x.yaml:8:12: planning: unknown key \"clerance_m\"; did you mean \"clearance_m\"?");
  EXPECT_EQ(error_of(kGoal + kFour + "faults:\n  - {t_s: 1, module: 0, mode: off}\n"),
            "x.yaml:8:1: faults: `faults` names modules by id, which a self-assembly's planner assigns (assembly.goal)");
  // A module pinned to a slot names one of the target's; a spare's id is the plan's.
  EXPECT_EQ(error_of(kGoal + kFour + "  - {first_module: 4, position_m: [0, 5, 1.5]}\n"),
            "x.yaml:8:6: initial[4].first_module: expected an integer from 0 to 3 (a level-1 assembly has 4 modules; or "
            "write `free`), got 4");
}

}  // namespace
}  // namespace ftasim::scenario

namespace ftasim::scenario {
namespace {

TEST(ScenarioLoader, AScatterDrawsTheModulesOfASelfAssembly) {
  const std::string goal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n";
  const Scenario s = parse_scenario(goal + "scatter: {count: 5, box: {min_m: [-4, -3, 0], max_m: [4, 3, 0]}, min_separation_m: 1.5}\n", "x.yaml");
  ASSERT_TRUE(s.scatter.has_value());
  EXPECT_EQ(s.scatter->count, 5);
  EXPECT_EQ(s.scatter->min_m, (std::array<double, 3>{-4, -3, 0}));
  EXPECT_EQ(s.scatter->max_m, (std::array<double, 3>{4, 3, 0}));
  EXPECT_EQ(s.scatter->min_separation_m, 1.5);
  EXPECT_TRUE(s.scatter->on_ground);
  EXPECT_TRUE(s.initial.empty());  // drawn when planned, from the run's seed
  const Scenario d = parse_scenario(goal + "scatter: {box: {min_m: [-4, -3, 1], max_m: [4, 3, 2]}, on_ground: false}\n", "x.yaml");
  EXPECT_EQ(d.scatter->count, 4);  // the target's
  EXPECT_EQ(d.scatter->min_separation_m, 1.0);
  EXPECT_FALSE(d.scatter->on_ground);
}

TEST(ScenarioLoader, ScatterRulesNameTheKey) {
  const std::string goal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n";
  const std::string box = "box: {min_m: [-4, -3, 0], max_m: [4, 3, 0]}";
  EXPECT_EQ(error_of("format: ftasim/1\nscatter: {" + box + "}\n"),
            "x.yaml:2:1: scatter: `scatter` places the modules of a self-assembly: it needs assembly.goal");
  EXPECT_EQ(error_of(goal + "scatter: {" + box + "}\ninitial: []\n"),
            "x.yaml:4:1: initial: give the modules either in `initial` or by `scatter`, not both");
  EXPECT_EQ(error_of(goal + "scatter: {count: 4}\n"), "x.yaml:3:1: scatter.box: required key is missing");
  EXPECT_EQ(error_of(goal + "scatter: {count: 3, " + box + "}\n"),
            "x.yaml:3:11: scatter.count: expected an integer from 4 to 80 (at least the target's modules, at most 4096 with "
            "spares), got 3");
  EXPECT_EQ(error_of(goal + "scatter: {box: {min_m: [-4, -3, 1], max_m: [4, 3, 1]}, on_ground: false}\n"),
            "x.yaml:3:37: scatter.box.max_m: expected a corner above min_m in every coordinate (1 is not above 1), got a list");
  EXPECT_EQ(error_of(goal + "scatter: {count: 40, box: {min_m: [-2, -2, 0], max_m: [2, 2, 0]}}\n"),
            "x.yaml:3:22: scatter.box: 40 modules at least 1 m apart need a box of at least 63 m^2 (16 m^2 given): their "
            "separation disks may cover half of it at most");
  EXPECT_EQ(error_of(goal + "scatter: {" + box + ", spacing_m: 2}\n"),
            "x.yaml:3:56: scatter: unknown key \"spacing_m\"");
}

}  // namespace
}  // namespace ftasim::scenario

namespace ftasim::scenario {
namespace {

TEST(ScenarioLoader, ASelfAssemblyModuleCarriesItsKnownFaults) {
  const std::string goal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n";
  const Scenario s = parse_scenario(goal + "initial:\n"
                                           "  - {first_module: free, position_m: [-2, -2, 1], faults: [{k: 3, mode: degraded, factor: 0.5}]}\n"
                                           "  - {first_module: free, position_m: [2, -2, 1]}\n"
                                           "  - {first_module: free, position_m: [2, 2, 1]}\n"
                                           "  - {first_module: free, position_m: [-2, 2, 1], faults: [{k: 0, mode: degraded, factor: 0.8},\n"
                                           "                                                          {k: 2, mode: degraded}]}\n",
                                    "x.yaml");
  ASSERT_EQ(s.initial[0].faults.size(), 1u);
  EXPECT_EQ(s.initial[0].faults[0], (KnownFault{3, FaultMode::Degraded, 0.5}));
  EXPECT_TRUE(s.initial[1].faults.empty());
  ASSERT_EQ(s.initial[3].faults.size(), 2u);
  EXPECT_EQ(s.initial[3].faults[1], (KnownFault{2, FaultMode::Degraded, 0.5}));  // the default factor
  const Scenario sc = parse_scenario(goal + "scatter:\n  box: {min_m: [-4, -4, 0], max_m: [4, 4, 0]}\n  count: 5\n"
                                            "  faulty: [{count: 2, faults: [{k: 1, mode: degraded, factor: 0.6}]}]\n",
                                     "x.yaml");
  ASSERT_EQ(sc.scatter->faulty.size(), 1u);
  EXPECT_EQ(sc.scatter->faulty[0].count, 2);
  EXPECT_EQ(sc.scatter->faulty[0].faults, (std::vector<KnownFault>{{1, FaultMode::Degraded, 0.6}}));
}

TEST(ScenarioLoader, KnownFaultsThatLeaveAModuleUnableToHoverAloneAreRefused) {
  const std::string goal = "format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\ninitial:\n";
  const std::string others = "  - {first_module: free, position_m: [2, -2, 1]}\n  - {first_module: free, position_m: [2, 2, 1]}\n"
                             "  - {first_module: free, position_m: [-2, 2, 1]}\n";
  const auto first = [&](const std::string& faults) {
    return error_of(goal + "  - {first_module: free, position_m: [-2, -2, 1], faults: " + faults + "}\n" + others);
  };
  EXPECT_EQ(first("[{k: 1, mode: off}]"),
            "x.yaml:4:51: initial[0].faults: with these faults the module cannot hover alone (analyze hover --level 0), and "
            "each module flies alone before it docks: a lone Tetracopter has four rotors for its four hover equations, none "
            "to spare");
  EXPECT_NE(first("[{k: 3, mode: degraded, factor: 0.05}]").find("cannot hover alone"), std::string::npos);
  EXPECT_EQ(first("[{k: 1, mode: stuck}]"),
            "x.yaml:4:67: initial[0].faults[0].mode: a module's known faults are off or degraded (a rotor stuck from the "
            "start is not planned for)");
  EXPECT_EQ(first("[{k: 1, mode: degraded}, {k: 1, mode: degraded}]"), "x.yaml:4:85: initial[0].faults[1].k: rotor 1 is listed twice");
  EXPECT_EQ(first("[{k: 4, mode: degraded}]"),
            "x.yaml:4:61: initial[0].faults[0].k: expected an integer from 0 to 3 (a module has rotors 0..3), got 4");
  EXPECT_EQ(first("[{k: 1, factor: 0.5}]"), "x.yaml:4:67: initial[0].faults[0].factor: factor is for mode: degraded");
  EXPECT_EQ(error_of("format: ftasim/1\ninitial:\n  - {faults: [{k: 1, mode: degraded}]}\n"),
            "x.yaml:3:6: initial[0].faults: a module's own faults are a self-assembly's (assembly.goal); otherwise use the "
            "`faults` section");
  EXPECT_EQ(error_of("format: ftasim/1\nassembly: {level: 1, goal: {position_m: [0, 0, 3]}}\n"
                     "scatter: {box: {min_m: [-4, -4, 0], max_m: [4, 4, 0]}, faulty: [{count: 3, faults: [{k: 0, mode: degraded}]},\n"
                     "                                                              {count: 2, faults: [{k: 1, mode: degraded}]}]}\n"),
            "x.yaml:4:64: scatter.faulty[1].count: the faulty groups hold 5 modules, more than the 4 drawn");
}

}  // namespace
}  // namespace ftasim::scenario
