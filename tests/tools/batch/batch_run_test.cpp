// Tests of tools/batch/batch_run: a run's inputs depend on the batch seed and its index only, [*] draws once per entry, values land at their keys, and a value that does not fit its key fails the run at that key.
#include "tools/batch/batch_run.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/scratch_folder.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::batch {
namespace {

namespace fs = std::filesystem;

BatchFile batch(const fs::path& d, const std::string& vary) {
  std::ofstream(d / "hover.yaml") << "format: ftasim/1\nassembly: {level: 1}\nsim: {duration_s: 2}\n";
  return parse_batch_file("format: ftasim-batch/1\nscenario: hover.yaml\nseed: 5\nvary:\n" + vary + "metrics: [status]\n",
                          (d / "b.yaml").string());
}

TEST(BatchRun, InputsDependOnTheSeedAndIndexAndLandAtTheirKeys) {
  const fs::path d = testing::scratch_folder("batch", "run");
  const BatchFile b = batch(d, "  - {key: \"initial[0].position_m[2]\", uniform: [2, 3]}\n"
                               "  - {key: \"uncertainty.modules[*].thrust_factor[1]\", normal: {mean: 1, sd: 0.05}}\n");
  const RunInputs a = run_inputs(b, 3), again = run_inputs(b, 3), other = run_inputs(b, 4);
  EXPECT_EQ(a.seed, run_seed(5, 3));
  EXPECT_EQ(a.scenario.sim.seed, a.seed);
  EXPECT_EQ(a.scenario, again.scenario);
  EXPECT_NE(a.scenario.initial[0].position_m[2], other.scenario.initial[0].position_m[2]);
  // One value for the position, one per module for the factor: 1 + 4, in draw order.
  ASSERT_EQ(a.values.size(), 5u);
  EXPECT_EQ(a.values[0].first, "initial[0].position_m[2]");
  EXPECT_EQ(a.values[4].first, "uncertainty.modules[3].thrust_factor[1]");
  EXPECT_EQ(a.scenario.initial[0].position_m[2], std::get<double>(a.values[0].second));
  ASSERT_EQ(a.scenario.uncertainty.modules.size(), 4u);
  for (int m = 0; m < 4; ++m) {
    EXPECT_EQ(a.scenario.uncertainty.modules[static_cast<std::size_t>(m)].thrust_factor[1],
              std::get<double>(a.values[static_cast<std::size_t>(1 + m)].second));
    EXPECT_EQ(a.scenario.uncertainty.modules[static_cast<std::size_t>(m)].thrust_factor[0], 1.0);  // not drawn: nominal
  }
  EXPECT_NE(a.scenario.uncertainty.modules[0].thrust_factor[1], a.scenario.uncertainty.modules[1].thrust_factor[1]);
  // Everything else is the base's.
  scenario::Scenario expected = b.base;
  expected.sim.seed = a.seed;
  expected.initial[0].position_m[2] = a.scenario.initial[0].position_m[2];
  expected.uncertainty = a.scenario.uncertainty;
  EXPECT_EQ(a.scenario, expected);
  fs::remove_all(d);
}

TEST(BatchRun, AValueThatDoesNotFitItsKeyFailsTheRunThere) {
  const fs::path d = testing::scratch_folder("batch", "run_bad");
  const BatchFile b = batch(d, "  - {key: sim.landing_speed_m_s, uniform: [-2, -1]}\n");
  try {
    run_inputs(b, 0);
    FAIL() << "a negative landing speed was taken";
  } catch (const scenario::ScenarioError& e) {
    EXPECT_EQ(e.path, "sim.landing_speed_m_s");
    EXPECT_NE(std::string(e.what()).find("with run 0's values"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::batch
