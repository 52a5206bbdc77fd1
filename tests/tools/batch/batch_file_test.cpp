// Tests of tools/batch/batch_file: a whole batch file read, and each kind of mistake one error at its file, line, column and key.
#include "tools/batch/batch_file.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/scratch_folder.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::batch {
namespace {

namespace fs = std::filesystem;

// A folder with a base scenario beside the batch files.
fs::path folder() {
  const fs::path d = testing::scratch_folder("batch", "file");
  std::ofstream(d / "hover.yaml") << "format: ftasim/1\nassembly: {level: 1}\nsim: {duration_s: 2}\n";
  return d;
}

BatchFile parse(const fs::path& d, const std::string& text) { return parse_batch_file(text, (d / "b.yaml").string()); }

std::string error_of(const fs::path& d, const std::string& text) {
  try {
    parse(d, text);
  } catch (const scenario::ScenarioError& e) {
    return std::string(e.what()).substr(d.string().size() + 1);  // from the file's name on
  }
  return "(no error)";
}

const std::string kHead = "format: ftasim-batch/1\nscenario: hover.yaml\n";

TEST(BatchFile, AWholeFileIsRead) {
  const fs::path d = folder();
  const BatchFile b = parse(d, kHead +
                                   "runs: 500\nseed: 9\nvary:\n"
                                   "  - {key: \"initial[0].position_m[0]\", uniform: [-1, 1]}\n"
                                   "  - {key: \"uncertainty.modules[*].thrust_factor[*]\", normal: {mean: 1, sd: 0.02}}\n"
                                   "  - {key: sim.landing_speed_m_s, truncated_normal: {mean: 0.5, sd: 0.2, min: 0.1, max: 1}}\n"
                                   "  - {key: \"wind.velocity_m_s[0]\", log_uniform: [0.1, 10]}\n"
                                   "  - {key: sim.seed, integers: [1, 100]}\n"
                                   "  - {key: controller.type, choice: [pid, lqr]}\n"
                                   "metrics: [status, max_tilt_deg, bodies_crashed]\n"
                                   "success:\n  upright: \"status == 'ok' and max_tilt_deg < 30\"\n  whole: bodies_crashed == 0\n");
  EXPECT_EQ(b.runs, 500);
  EXPECT_EQ(b.seed, 9u);
  EXPECT_EQ(b.base.assembly.level, 1);
  ASSERT_EQ(b.vary.size(), 6u);
  EXPECT_EQ(b.vary[1].key_text, "uncertainty.modules[*].thrust_factor[*]");
  EXPECT_TRUE(std::holds_alternative<Normal>(b.vary[1].distribution));
  EXPECT_EQ(std::get<TruncatedNormal>(b.vary[2].distribution).hi, 1.0);
  EXPECT_EQ(std::get<IntegerRange>(b.vary[4].distribution).hi, 100);
  EXPECT_EQ(std::get<Choice>(b.vary[5].distribution).values, (std::vector<std::string>{"pid", "lqr"}));
  EXPECT_EQ(b.metrics.size(), 3u);
  ASSERT_EQ(b.success.size(), 2u);
  EXPECT_EQ(b.success[0].name, "upright");
  EXPECT_TRUE(b.success[1].expression.holds(nlohmann::json{{"bodies_crashed", 0}}));
  fs::remove_all(d);
}

TEST(BatchFile, EachMistakeIsOneErrorAtItsKey) {
  const fs::path d = folder();
  const std::string m = "metrics: [status]\n";
  EXPECT_EQ(error_of(d, "format: ftasim/1\nscenario: hover.yaml\n" + m), "b.yaml:1:1: format: expected ftasim-batch/1, got \"ftasim/1\"");
  EXPECT_EQ(error_of(d, kHead + m + "rnus: 3\n"), "b.yaml:4:1: unknown key \"rnus\"; did you mean \"runs\"?");
  EXPECT_EQ(error_of(d, kHead), "b.yaml:1:1: metrics: required key is missing");
  EXPECT_EQ(error_of(d, kHead + m + "runs: 0\n"), "b.yaml:4:1: runs: expected an integer from 1 to 100000000, got 0");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: sim.seed, uniform: [2, 1]}\n"),
            "b.yaml:5:34: vary[0].uniform[1]: expected a number at least the lower bound (2), got 1");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: sim.seed, uniform: [0, 1], normal: {sd: 1}}\n"),
            "b.yaml:5:5: vary[0]: a vary entry has one distribution, this one 2 (uniform and normal)");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: sim.seed}\n"),
            "b.yaml:5:5: vary[0]: a vary entry needs one distribution: uniform, normal, truncated_normal, log_uniform, integers or choice");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: x, normal: {mean: 1, sd: 0}}\n"),
            "b.yaml:5:32: vary[0].normal.sd: expected a positive number, got 0");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: x, log_uniform: [0, 1]}\n"),
            "b.yaml:5:28: vary[0].log_uniform[0]: expected a positive number (its logarithm is drawn), got 0");
  EXPECT_EQ(error_of(d, kHead + m + "vary:\n  - {key: \"a[x]\", uniform: [0, 1]}\n"),
            "b.yaml:5:6: vary[0].key: key path \"a[x]\": expected an index (0 to 999999999) or * at character 3");
  EXPECT_EQ(error_of(d, kHead + m + "success: {ok: \"stauts == 'ok'\"}\n"),
            "b.yaml:4:11: success.ok: success expression \"stauts == 'ok'\": unknown metric \"stauts\" (the batch's metrics: status) at character 1");
  EXPECT_EQ(error_of(d, "format: ftasim-batch/1\nscenario: none.yaml\n" + m).substr(0, 10), "none.yaml:");
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::batch
