// Tests of resolved_yaml: complete, commented, and read back by the loader into an equal Scenario.
#include "tools/scenario/scenario_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>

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
    const Scenario again = parse_scenario(text, loaded.source);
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
  const std::string text = resolved_yaml(parse_scenario("format: ftasim/1\n", "m.yaml"));
  for (const char* line : {"format: ftasim/1\n", "name: \"m\"\n", "    k_thrust_N_per_rad2s2: 1.716e-06\n",
                           "    k_drag_Nm_per_rad2s2: 2.4024e-08\n", "    efficiency: [0.38, 0.38, 0.38, 0.56]\n",
                           "    spin: [1, -1, 1, -1]\n", "    mode: auto\n", "    youngs_modulus_Pa: 150000000000\n",
                           "  representation: collapsed\n", "  - level: 0\n", "    position_m: [0, 0, 1]\n",
                           "payloads: []\n", "  seed: 1\n", "  dir: \"out\"\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << "\nin\n" << text;
}

TEST(ScenarioWriter, AwkwardValuesRoundTripExactly) {
  Scenario s = parse_scenario("format: ftasim/1\nassembly: {level: 1}\ninitial: [{first_module: 0}, {first_module: 1}, "
                              "{first_module: 2}, {first_module: 3}]\n",
                              "dir/odd.yaml");
  s.name = "quote \" backslash \\ tab \t newline \n unicode \xc3\xa9 #not a comment: [x]";
  s.description = "";
  s.module.rotor.k_thrust_N_per_rad2s2 = 0.1 + 0.2;  // 0.30000000000000004
  s.module.rotor.inertia_kgm2 = 5e-324;               // smallest subnormal
  s.module.geometry.submodule_edge_m = 1.0 / 3.0;
  s.module.parts.plate_offset_m = {-0.0, -1e-300, 1.7976931348623157e308};
  s.module.latch.mode = assembly::LatchMode::On;
  s.assembly.representation = Representation::Links;
  s.initial[2].rpy_deg = {180.0, -90.0, 359.99999999999994};
  s.initial[3].velocity_m_s = {1e21, 2.5e-7, 123456789.125};
  s.payloads = {Payload{"a", 0.1, 3, 1}, Payload{"b", 7.0, 0, 4}};
  s.sim.seed = std::numeric_limits<std::uint64_t>::max();
  s.sim.control_rate_hz = 1000.0 / 3.0;
  s.outputs.dir = "C:\\runs\\\"odd\"";
  const std::string text = resolved_yaml(s);
  const Scenario again = parse_scenario(text, s.source);
  EXPECT_EQ(again, s) << text;
  EXPECT_EQ(again.module.rotor.k_thrust_N_per_rad2s2, 0.1 + 0.2);
  EXPECT_EQ(again.name, s.name);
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
