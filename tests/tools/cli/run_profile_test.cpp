// Tests of `ftasim run --profile`: profile.json's keys and counts, the table printed from it, the other outputs unchanged.
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/recorder.h"
#include "engine/stage_profile.h"
#include "tests/tools/cli/run_ftasim.h"
#include "tools/cli/run_profile.h"
#include "tools/scenario/scenario_loader.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace ftasim::testing;

// The keys of the three tables of docs/outputs.md's profile.json section (the file's, each stage's,
// the merges'), read from the doc itself: a key added to the file and not to the doc fails here.
std::vector<std::set<std::string>> documented_keys() {
  const std::string doc = slurp(FTASIM_SOURCE_DIR "/docs/outputs.md");
  const std::size_t from = doc.find("## `profile.json`");
  if (from == std::string::npos) throw std::runtime_error("docs/outputs.md has no profile.json section");
  const std::string section = doc.substr(from, doc.find("\n## ", from + 1) - from);
  std::vector<std::set<std::string>> tables;
  bool in_table = false;
  std::istringstream lines(section);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `", 0) != 0) {  // not a key row: a header, a rule, or the end of a table
      if (line.rfind("|", 0) != 0) in_table = false;
      continue;
    }
    if (!in_table) tables.emplace_back();
    in_table = true;
    const std::string cell = line.substr(1, line.find('|', 1) - 1);  // "`scenario`, `seed`" names two
    static const std::regex key("`([a-z_]+)`");
    for (std::sregex_iterator it(cell.begin(), cell.end(), key), end; it != end; ++it) tables.back().insert((*it)[1]);
  }
  return tables;
}

std::set<std::string> keys_of(const json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

std::map<std::string, std::string> contents_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = slurp(e.path());
  return files;
}

const json& stage(const json& p, const std::string& name) {
  for (const json& s : p["stages"])
    if (s["name"] == name) return s;
  throw std::runtime_error("no stage " + name);
}

// The shape every profile.json has, whatever the scenario.
void expect_documented_shape(const json& p, const json& summary) {
  const auto documented = documented_keys();
  ASSERT_EQ(documented.size(), 3u) << "the file's keys, a stage's, the merges'";
  EXPECT_EQ(keys_of(p), documented[0]);
  EXPECT_EQ(keys_of(p["merges"]), documented[2]);
  ASSERT_EQ(p["stages"].size(), ftasim::engine::kStageNames.size()) << "every stage, ran or not";
  double share = 0, total_s = 0;
  for (std::size_t i = 0; i < ftasim::engine::kStageNames.size(); ++i) {
    const json& s = p["stages"][i];
    EXPECT_EQ(keys_of(s), documented[1]);
    EXPECT_EQ(s["name"], std::string(ftasim::engine::kStageNames[i])) << "in the fixed order";
    EXPECT_GE(s["threads"].get<int>(), 1);
    EXPECT_LE(s["threads"].get<int>(), p["threads"].get<int>()) << "a stage runs on the run's threads at most";
    if (s["name"] == "integrate" || s["name"] == "record") {
      EXPECT_EQ(s["threads"], 1) << "serial stages";
    }
    const double calls = s["calls"].get<double>();
    EXPECT_NEAR(s["mean_us"].get<double>(), calls > 0 ? 1e6 * s["total_s"].get<double>() / calls : 0.0, 1e-9);
    share += s["share"].get<double>();
    total_s += s["total_s"].get<double>();
  }
  EXPECT_NEAR(share, 1.0, 1e-9);
  EXPECT_NEAR(total_s, p["stages_total_s"].get<double>(), 1e-12);
  // The stages are timed inside the run's wall time.
  EXPECT_LE(p["stages_total_s"].get<double>(), p["wall_s"].get<double>());
  EXPECT_GT(p["wall_s"].get<double>(), 0.0);
  EXPECT_NEAR(p["real_time_factor"].get<double>(), p["simulated_s"].get<double>() / p["wall_s"].get<double>(), 1e-9);
  EXPECT_EQ(p["threads"], std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) << "--threads defaults to all cores";
  EXPECT_EQ(p["hardware_concurrency"], std::thread::hardware_concurrency());
  EXPECT_FALSE(p["ftasim_version"].get<std::string>().empty());
  EXPECT_EQ(p["build_type"], "Release") << "ctest runs the Release build";
  EXPECT_EQ(p["scenario"], summary["scenario"]);
  EXPECT_EQ(p["seed"], summary["seed"]);
  EXPECT_EQ(p["steps"], summary["steps"]);
  EXPECT_EQ(p["simulated_s"], summary["duration_s"]);
  const json& m = p["merges"];
  EXPECT_EQ(m["count"], summary["merges"]);
  ASSERT_EQ(m["wall_s"].size(), m["count"].get<std::size_t>());
  double sum = 0, largest = 0;
  for (const json& w : m["wall_s"]) {
    EXPECT_GT(w.get<double>(), 0.0);
    sum += w.get<double>();
    largest = std::max(largest, w.get<double>());
  }
  EXPECT_NEAR(m["total_s"].get<double>(), sum, 1e-12);
  EXPECT_EQ(m["max_s"].get<double>(), largest);
}

// The stages of every step are called once a step, the control stages once a control step.
void expect_calls(const json& p, const std::string& scenario_path) {
  const auto s = ftasim::scenario::load_scenario(FTASIM_SOURCE_DIR "/" + scenario_path);
  const std::int64_t steps = p["steps"].get<std::int64_t>();
  const auto every = static_cast<std::int64_t>(std::llround(s.sim.physics_rate_hz / s.sim.control_rate_hz));
  for (const char* name : {"sense", "rotors", "integrate", "monitor", "record"}) EXPECT_EQ(stage(p, name)["calls"], steps) << name;
  for (const char* name : {"guide", "control"}) EXPECT_EQ(stage(p, name)["calls"], (steps + every - 1) / every) << name;
}

TEST(RunProfile, ProfileJsonHasEveryDocumentedKeyAndTheOtherOutputsAreThoseOfARunWithout) {
  const fs::path d = scratch("profile_dock");
  const fs::path out = d / "out";
  const std::string scenario = "scenarios/dock_pair.yaml";  // a merge, in a second of wall time
  const Result with = run_ftasim("run " + scenario + " --out '" + out.string() + "' --profile");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  const auto profiled = contents_of(out);
  // Every output name, profile.json too, but a self-assembly's plan.json and planned.yaml and latch_loads.csv (off).
  ASSERT_EQ(profiled.size(), ftasim::engine::run_output_names().size() - 3) << "every output name, profile.json too";
  const json p = json::parse(profiled.at("profile.json"));
  const json summary = json::parse(profiled.at("summary.json"));
  expect_documented_shape(p, summary);
  expect_calls(p, scenario);
  EXPECT_GE(p["merges"]["count"], 1);
  EXPECT_GT(stage(p, "dock")["calls"], 0);
  EXPECT_LE(stage(p, "dock")["calls"], p["steps"]);
  // The table on stdout is the file's numbers, printed.
  const std::string table = ftasim::cli::profile_table(p);
  ASSERT_GE(with.out.size(), table.size());
  EXPECT_EQ(with.out.substr(with.out.size() - table.size()), table) << with.out;
  EXPECT_NE(table.find("merges: 1,"), std::string::npos) << table;

  // The same run without --profile: the same bytes in every other output, and the earlier run's
  // profile.json removed (it would describe a run that is no longer in the folder).
  const Result without = run_ftasim("run " + scenario + " --out '" + out.string() + "'");
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_EQ(without.out.find("stage profile"), std::string::npos);
  auto plain = contents_of(out);
  EXPECT_FALSE(plain.count("profile.json")) << "a stale profile.json was left";
  auto expected = profiled;
  expected.erase("profile.json");
  EXPECT_EQ(plain.size(), expected.size());
  for (const auto& [name, bytes] : expected) EXPECT_TRUE(plain[name] == bytes) << name << " changed with --profile";
  fs::remove_all(d);
}

TEST(RunProfile, AStageThatNeverRanIsListedWithZeros) {
  const fs::path d = scratch("profile_hover");
  const std::string scenario = "scenarios/hover_tetracopter.yaml";  // one body: nothing to dock
  const Result r = run_ftasim("run " + scenario + " --out '" + (d / "out").string() + "' --profile");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json p = json::parse(slurp(d / "out" / "profile.json"));
  expect_documented_shape(p, json::parse(slurp(d / "out" / "summary.json")));
  expect_calls(p, scenario);
  const json& dock = stage(p, "dock");
  EXPECT_EQ(dock["calls"], 0);
  EXPECT_EQ(dock["total_s"], 0.0);
  EXPECT_EQ(dock["mean_us"], 0.0);
  EXPECT_EQ(dock["share"], 0.0);
  EXPECT_EQ(p["merges"], json({{"count", 0}, {"wall_s", json::array()}, {"total_s", 0.0}, {"max_s", 0.0}}));
  EXPECT_EQ(ftasim::cli::profile_table(p).find("dock"), std::string::npos) << "the table lists the stages that ran";
  fs::remove_all(d);
}

}  // namespace
