// End-to-end tests of the ftasim command line: run and every analyze verb, their JSON, and bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/cli/run_ftasim.h"

#include "assembly/assembly_mass.h"
#include "tools/scenario/scenario_loader.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace ftasim::testing;

json parse_json_stdout(const Result& r) {
  // The whole of stdout must be one JSON object: json::parse rejects anything after it.
  json j = json::parse(r.out);
  EXPECT_TRUE(j.is_object());
  return j;
}

TEST(Cli, RunWritesTheResolvedScenarioAndModel) {
  const fs::path out = scratch("run");
  const Result r = run_ftasim("run scenarios/default.yaml --out '" + out.string() + "' --seed 42");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(out.string()), std::string::npos) << "tells where the outputs went";
  const auto resolved = ftasim::scenario::load_scenario((out / "scenario.resolved.yaml").string());
  const auto original = ftasim::scenario::load_scenario(FTASIM_SOURCE_DIR "/scenarios/default.yaml");
  EXPECT_EQ(resolved.sim.seed, 42u);  // --seed overrides sim.seed
  EXPECT_EQ(resolved.assembly.level, original.assembly.level);
  EXPECT_EQ(resolved.module.rotor.k_thrust_N_per_rad2s2, original.module.rotor.k_thrust_N_per_rad2s2);
  const json model = json::parse(slurp(out / "model.json"));
  const int level = original.assembly.level;
  EXPECT_EQ(model["level"], level);
  EXPECT_EQ(model["rotors"], 4 << (2 * level));
  double payload = 0;
  for (const auto& p : original.payloads) payload += p.mass_kg;
  EXPECT_NEAR(model["mass_kg"].get<double>(), ftasim::assembly::assembly_mass(original.module, level).total.mass_kg + payload,
              1e-12);
  fs::remove_all(out);
}

TEST(Cli, SameScenarioAndSeedGiveByteIdenticalOutputs) {
  const fs::path a = scratch("same_a"), b = scratch("same_b");
  ASSERT_EQ(run_ftasim("run scenarios/default.yaml --out '" + a.string() + "'").exit_code, 0);
  ASSERT_EQ(run_ftasim("run scenarios/default.yaml --out '" + b.string() + "'").exit_code, 0);
  for (const char* f : {"summary.json", "timeseries.csv", "events.jsonl", "replay.ftr", "scenario.resolved.yaml", "model.json"}) {
    const std::string x = slurp(a / f), y = slurp(b / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs between two runs";
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// Recording every physics step: a waypoint event (stamped at the start of a step) goes into the
// replay before that step's frame, so the replay's time order holds and `replay info` reads it.
TEST(Cli, RecordingAtThePhysicsRateKeepsEventsInTimeOrder) {
  const fs::path d = scratch("record_every_step");
  std::ofstream(d / "every.yaml") << "format: ftasim/1\ninitial:\n  - level: 0\n    first_module: 0\n"
                                     "    position_m: [0, 0, 1]\n    waypoints:\n"
                                     "      - {t_s: 0.1, position_m: [0.1, 0, 1]}\n"
                                     "sim:\n  duration_s: 0.3\n  record_rate_hz: 1000\n";
  const Result r = run_ftasim("run '" + (d / "every.yaml").string() + "' --out '" + (d / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Result info = run_ftasim("replay info '" + (d / "out" / "replay.ftr").string() + "' --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const json j = parse_json_stdout(info);
  EXPECT_EQ(j["frames"], 301);
  fs::remove_all(d);
}

TEST(Cli, AnalyzeInertiaJson) {
  const Result r = run_ftasim("analyze inertia --level 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["modules"], 4);
  EXPECT_EQ(j["rotors"], 16);
  EXPECT_NEAR(j["mass_kg"].get<double>(), 3.1, 1e-12);  // the paper's 16-rotor FTA
  EXPECT_NEAR(j["module_mass_kg"].get<double>(), 0.775, 1e-12);
  EXPECT_NEAR(j["module_circumradius_m"].get<double>(), 0.5 * std::sqrt(1.5) * 2 * 0.24455, 1e-12);
  ASSERT_EQ(j["com_m"].size(), 3u);
  ASSERT_EQ(j["inertia_kgm2"].size(), 3u);
  // About the com, world axes: I_1 = 4 I_0 + (8/3) m_0 r^2 1 (the generation rule, one level).
  const double r0 = j["module_circumradius_m"].get<double>(), m0 = j["module_mass_kg"].get<double>();
  for (int a = 0; a < 3; ++a) {
    ASSERT_EQ(j["inertia_kgm2"][a].size(), 3u);
    for (int b = 0; b < 3; ++b) {
      const double expected = 4 * j["module_inertia_kgm2"][a][b].get<double>() + (a == b ? 8.0 / 3.0 * m0 * r0 * r0 : 0.0);
      EXPECT_NEAR(j["inertia_kgm2"][a][b].get<double>(), expected, 1e-12);
    }
  }
}

TEST(Cli, AnalyzeDisksJson) {
  const Result r = run_ftasim("analyze disks --level 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["rotors"], 64);
  EXPECT_EQ(j["overlapping_pairs"], 0);
  EXPECT_EQ(j["touching_pairs"], 3 * (64 - 27));
  EXPECT_NEAR(j["disk_area_over_base_area"].get<double>(), M_PI / (3 * std::sqrt(3.0)), 1e-12);
  EXPECT_EQ(j["prop_overlapping_pairs"], 0);
  EXPECT_TRUE(j.contains("prop_disk_area_over_base_area"));
}

TEST(Cli, AnalyzeTopologyJson) {
  const Result r = run_ftasim("analyze topology --level 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["level"], 3);
  EXPECT_EQ(j["tetrahedra"], 256);
  EXPECT_EQ(j["members"], 6 * 256);
  EXPECT_EQ(j["joints"], 2 * 256 + 2);
  EXPECT_EQ(j["statically_determinate"], true);
}

// analyze truss --json gives the whole model: from its nodes, bars, forces, loads and reactions
// alone every joint is in equilibrium (the check anyone can make), and the summary keys agree
// with the per-member forces; the buckling loads are Euler's for the default tube (PHYSICS.md 1b:
// about 660 N at K = 1).
TEST(Cli, AnalyzeTrussJsonHoldsACheckableModel) {
  const Result r = run_ftasim("analyze truss --level 1 --case corners --payload-kg 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["case"], "corners");
  EXPECT_EQ(j["members"], 96);
  EXPECT_EQ(j["joints"], 34);
  EXPECT_TRUE(j["hover_feasible"].get<bool>());
  EXPECT_NEAR(j["buckling_load_K1_N"].get<double>(), 660.0, 5.0);
  EXPECT_NEAR(j["buckling_load_K2_N"].get<double>(), j["buckling_load_K1_N"].get<double>() / 4.0, 1e-9);
  const auto& nodes = j["nodes_m"];
  const auto& bars = j["bars"];
  const auto& force = j["axial_force_N"];
  std::vector<Eigen::Vector3d> sum(nodes.size(), Eigen::Vector3d::Zero());
  double largest = 0.0, tension = 0.0, compression = 0.0;
  const auto vec = [](const json& v) { return Eigen::Vector3d(v[0], v[1], v[2]); };
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    sum[i] = vec(j["external_load_N"][i]) + vec(j["support_reaction_N"][i]);
    largest = std::max(largest, vec(j["external_load_N"][i]).norm());
  }
  for (std::size_t m = 0; m < bars.size(); ++m) {
    const int a = bars[m][0], b = bars[m][1];
    const Eigen::Vector3d u = (vec(nodes[b]) - vec(nodes[a])).normalized();
    const double n = force[m];
    sum[a] += n * u;
    sum[b] -= n * u;
    tension = std::max(tension, n);
    compression = std::max(compression, -n);
  }
  for (const auto& v : sum) EXPECT_LT(v.norm(), 1e-9 * largest);
  EXPECT_EQ(j["max_tension_N"].get<double>(), tension);
  EXPECT_EQ(j["max_compression_N"].get<double>(), compression);
  EXPECT_LT(j["max_support_reaction_N"].get<double>(), 1e-9 * j["weight_N"].get<double>());  // hovering: balanced
  EXPECT_EQ(run_ftasim("analyze truss --level 1 --case sideways").exit_code, 2);
  // --render writes the picture (a PNG) beside the same table.
  const fs::path png = scratch("analyze_truss") / "truss.png";
  const Result drawn = run_ftasim("analyze truss --level 1 --render '" + png.string() + "'");
  ASSERT_EQ(drawn.exit_code, 0) << drawn.err;
  EXPECT_NE(drawn.out.find("largest compression"), std::string::npos);
  EXPECT_EQ(slurp(png).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

// analyze configs needs no level; its classes hold every usable configuration once.
TEST(Cli, AnalyzeConfigsJson) {
  const Result r = run_ftasim("analyze configs --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["configurations"], 256);
  int members = 0;
  for (const auto& c : j["classes"]) {
    members += c["members"].get<int>();
    EXPECT_GT(c["lift_over_rotor_thrust"].get<double>(), 0.0);
    EXPECT_NEAR(Eigen::Vector3d(c["hover_axis_body"][0], c["hover_axis_body"][1], c["hover_axis_body"][2]).norm(), 1.0, 1e-12);
  }
  EXPECT_EQ(members, j["usable"].get<int>());
  EXPECT_LE(j["usable"].get<int>(), j["zero_torque"].get<int>());
}

TEST(Cli, AnalyzeHoverJson) {
  const Result r = run_ftasim("analyze hover --level 1 --failed 0,5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["rotors"], 16);
  EXPECT_NEAR(j["mass_kg"].get<double>(), 3.1, 1e-12);
  EXPECT_EQ(j["failed"], json({0, 5}));
  EXPECT_EQ(j["feasible"], true);
  // The allocation holds the weight with the failed rotors at zero.
  ASSERT_EQ(j["rotor_thrust_N"].size(), 16u);
  double total = 0;
  for (const auto& t : j["rotor_thrust_N"]) total += t.get<double>();
  EXPECT_NEAR(total, 3.1 * 9.80665, 1e-6);
  EXPECT_NEAR(j["rotor_thrust_N"][0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["rotor_thrust_N"][5].get<double>(), 0.0, 1e-9);
  for (const char* key : {"thrust_up_N", "thrust_down_N", "roll_Nm", "pitch_Nm", "yaw_Nm"}) EXPECT_GT(j["reserves"][key].get<double>(), 0.0) << key;
  // The margin: positive while hover is feasible, and no larger than any reserve (each reserve
  // is a distance from G to the boundary along one axis).
  ASSERT_TRUE(j.contains("control_margin"));
  const double margin = j["control_margin"].get<double>();
  EXPECT_GT(margin, 0.0);
  for (const char* key : {"roll_Nm", "pitch_Nm", "yaw_Nm", "thrust_up_N"}) EXPECT_LE(margin, j["reserves"][key].get<double>() + 1e-9) << key;
  // Failures only take authority away: every reserve of the healthy set is at least as large.
  const json healthy = parse_json_stdout(run_ftasim("analyze hover --level 1 --json"));
  EXPECT_EQ(healthy["failed"], json::array());
  for (const char* key : {"thrust_up_N", "roll_Nm", "pitch_Nm", "yaw_Nm"})
    EXPECT_GE(healthy["reserves"][key].get<double>(), j["reserves"][key].get<double>() - 1e-9) << key;
  // A lone Tetracopter with a rotor failed cannot hover (PHYSICS.md section 6); a heavier load
  // than the rotors carry neither.
  const json lone = parse_json_stdout(run_ftasim("analyze hover --level 0 --failed 2 --json"));
  EXPECT_EQ(lone["feasible"], false);
  EXPECT_LT(lone["control_margin"].get<double>(), 0.0);
  EXPECT_TRUE(lone["rotor_thrust_N"].is_null());
  EXPECT_EQ(lone["reserves"]["roll_Nm"], 0.0);
  EXPECT_EQ(parse_json_stdout(run_ftasim("analyze hover --level 1 --mass-kg 100 --json"))["feasible"], false);
  // The paper's identical rotors: with 2 N each, 16 rotors lift at most 32 N.
  EXPECT_EQ(parse_json_stdout(run_ftasim("analyze hover --level 1 --rotor-max-thrust-N 2 --json"))["feasible"], true);
  EXPECT_EQ(parse_json_stdout(run_ftasim("analyze hover --level 1 --rotor-max-thrust-N 1.8 --json"))["feasible"], false);
}

TEST(Cli, AnalyzeHoverBeyondLevelThreeGivesTheCertifiedInterval) {
  const json j = parse_json_stdout(run_ftasim("analyze hover --level 4 --failed 0,1,2,3 --json"));
  EXPECT_TRUE(j["control_margin"].is_null());
  const double lower = j["control_margin_lower"].get<double>(), upper = j["control_margin_upper"].get<double>();
  EXPECT_GT(lower, 0.0);
  EXPECT_LE(lower, upper);
  EXPECT_LE(upper, j["reserves"]["yaw_Nm"].get<double>() + 1e-9);
  // Up to level 3 the exact value is all three keys.
  const json exact = parse_json_stdout(run_ftasim("analyze hover --level 1 --json"));
  EXPECT_EQ(exact["control_margin"], exact["control_margin_lower"]);
  EXPECT_EQ(exact["control_margin"], exact["control_margin_upper"]);
}

TEST(Cli, AnalyzeFaultsJson) {
  const json j = parse_json_stdout(run_ftasim("analyze faults --level 1 --json"));
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["rotors"], 16);
  EXPECT_EQ(j["proven"], true);
  EXPECT_EQ(j["lower_bound_by"], "exhaustive");
  EXPECT_EQ(j["time_limited"], false);
  const int min_fatal = j["min_fatal"].get<int>();
  EXPECT_EQ(j["lower_bound"], min_fatal);
  EXPECT_EQ(j["upper_bound"], min_fatal);
  ASSERT_EQ(j["example_fatal_set"].size(), static_cast<std::size_t>(min_fatal));
  EXPECT_GT(min_fatal, 1);
  // The example, asked of analyze hover: infeasible; one rotor fewer of it: feasible.
  std::string set, smaller;
  for (const auto& r : j["example_fatal_set"]) {
    if (!set.empty()) set += ',';
    set += std::to_string(r.get<int>());
  }
  smaller = set.substr(set.find(',') + 1);
  EXPECT_EQ(parse_json_stdout(run_ftasim("analyze hover --level 1 --failed " + set + " --json"))["feasible"], false);
  EXPECT_EQ(parse_json_stdout(run_ftasim("analyze hover --level 1 --failed " + smaller + " --json"))["feasible"], true);
  EXPECT_GT(j["control_margin_healthy"].get<double>(), 0.0);
  ASSERT_EQ(j["rotors_geometry"].size(), 16u);
  const json& r5 = j["rotors_geometry"][5];
  EXPECT_EQ(r5["index"], 5);
  EXPECT_EQ(r5["module"], 1);
  EXPECT_EQ(r5["position_m"].size(), 3u);
  EXPECT_EQ(std::abs(r5["spin"].get<int>()), 1);
  EXPECT_GT(r5["max_thrust_N"].get<double>(), 0.0);
  EXPECT_NE(r5["yaw_per_thrust_m"].get<double>(), 0.0);
  // Heavier, it takes fewer failures (PHYSICS.md section 6); level 2 by the facet pass.
  const json heavy = parse_json_stdout(run_ftasim("analyze faults --level 1 --mass-kg 5 --json"));
  EXPECT_LT(heavy["min_fatal"].get<int>(), min_fatal);
  const json two = parse_json_stdout(run_ftasim("analyze faults --level 2 --json"));
  EXPECT_EQ(two["lower_bound_by"], "facets");
  EXPECT_EQ(two["proven"], true);
  // Beyond level 3: bounds, with the budget honoured and the answer marked unproven.
  const json four = parse_json_stdout(run_ftasim("analyze faults --level 4 --node-limit 500 --json"));
  EXPECT_EQ(four["proven"], false);
  EXPECT_LE(four["nodes"].get<int>(), 500);
  EXPECT_LT(four["lower_bound"].get<int>(), four["upper_bound"].get<int>());
  EXPECT_TRUE(four["control_margin_healthy"].is_null());
  EXPECT_GT(four["control_margin_healthy_lower"].get<double>(), 0.0);
  // A time cap that cuts the search short says so (its answer then depends on the machine),
  // and still gives a fatal set and bounds in order.
  const json capped = parse_json_stdout(run_ftasim("analyze faults --level 4 --time-limit-s 0.001 --json"));
  EXPECT_EQ(capped["time_limited"], true);
  EXPECT_LE(capped["lower_bound"].get<int>(), capped["upper_bound"].get<int>());
  EXPECT_EQ(capped["example_fatal_set"].size(), capped["upper_bound"].get<std::size_t>());
}

TEST(Cli, AnalyzeTablesAreReadable) {
  for (const char* verb : {"inertia", "disks", "topology", "hover", "faults"}) {
    const Result r = run_ftasim(std::string("analyze ") + verb + " --level 2");
    EXPECT_EQ(r.exit_code, 0) << verb << ": " << r.err;
    EXPECT_NE(r.out.find("2-assembly"), std::string::npos) << verb;
    EXPECT_FALSE(json::accept(r.out)) << verb << " prints a table, not JSON, by default";
  }
}

TEST(Cli, AnalyzeTakesModuleParametersFromAScenario) {
  const fs::path d = scratch("analyze_scenario");
  std::ofstream(d / "big.yaml") << "format: ftasim/1\nassembly:\n  level: 2\nmodule:\n  geometry:\n    submodule_edge_m: 0.5\n";
  const Result r = run_ftasim("analyze inertia --json --scenario '" + (d / "big.yaml").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json_stdout(r);
  EXPECT_EQ(j["level"], 2);  // the scenario's level when --level is not given
  EXPECT_NEAR(j["module_circumradius_m"].get<double>(), 0.5 * std::sqrt(1.5) * 1.0, 1e-12);
  const Result with_level = run_ftasim("analyze topology --json --level 0 --scenario '" + (d / "big.yaml").string() + "'");
  EXPECT_EQ(parse_json_stdout(with_level)["joints"], 10);  // --level wins over the scenario's
  fs::remove_all(d);
}

TEST(Cli, BadFlagsExitTwoWithOneLine) {
  for (const char* args : {"analyze inertia --level 9", "analyze inertia --level x", "analyze disks --bogus",
                           "analyze topology", "run", "frobnicate", "run scenarios/default.yaml --seed -3",
                           "analyze hover --level 1 --failed 16", "analyze hover --level 1 --failed 1,1",
                           "analyze hover --level 1 --failed 1,,2", "analyze hover --level 1 --failed -1",
                           "analyze hover --level 1 --mass-kg 0", "analyze hover --level 1 --rotor-max-thrust-N nan",
                           "analyze faults --level 2 --node-limit 0", "analyze faults --level 2 --time-limit-s nan",
                           "analyze faults --level 2 --failed 1", "analyze faults --level 2 --mass-kg -1"}) {
    const Result r = run_ftasim(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

TEST(Cli, HelpExitsZero) {
  for (const char* args : {"--help", "run --help", "analyze --help", "analyze inertia --help"}) {
    const Result r = run_ftasim(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args;
  }
}

TEST(Cli, BadScenarioNamesFileLineAndFieldAndWritesNothing) {
  const fs::path d = scratch("bad_scenario");
  std::ofstream(d / "bad.yaml") << "format: ftasim/1\nmodule:\n  rotor:\n    k_thrust_N_per_rad2s2: abc\n";
  const fs::path out = d / "out";
  const Result r = run_ftasim("run '" + (d / "bad.yaml").string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((d / "bad.yaml").string() + ":4:5: module.rotor.k_thrust_N_per_rad2s2:"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out)) << "a rejected scenario writes no outputs";
  const Result missing = run_ftasim("run '" + (d / "none.yaml").string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.yaml"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(d);
}

}  // namespace
