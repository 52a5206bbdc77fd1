// Tests of tools/batch/batch_runner: the rows and the summary the same on one thread and on two, in any order of indices; failed runs counted and left out of the statistics.
#include "tools/batch/batch_runner.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/scratch_folder.h"
#include "tools/batch/batch_statistics.h"

namespace ftasim::batch {
namespace {

namespace fs = std::filesystem;

BatchFile batch(const fs::path& d) {
  std::ofstream(d / "hover.yaml") << "format: ftasim/1\ninitial: [{position_m: [0, 0, 2]}]\nsim: {duration_s: 0.5}\n";
  // A landing speed drawn below zero fails its run (about a third of them).
  return parse_batch_file("format: ftasim-batch/1\nscenario: hover.yaml\nseed: 4\nruns: 12\nvary:\n"
                          "  - {key: \"wind.velocity_m_s[0]\", uniform: [0, 4]}\n"
                          "  - {key: sim.landing_speed_m_s, uniform: [-0.5, 1]}\n"
                          "metrics: [status, final_position_error_m, bodies_crashed]\n"
                          "success:\n  close: final_position_error_m < 0.01\n",
                          (d / "b.yaml").string());
}

std::string dump(const std::vector<RunRow>& rows) {
  std::string s;
  for (const RunRow& r : rows) s += row_json(r).dump() + "\n";
  return s;
}

TEST(BatchRunner, TheSameRowsAndSummaryOnOneThreadAndOnTwo) {
  const fs::path d = testing::scratch_folder("batch", "runner");
  const BatchFile b = batch(d);
  std::vector<std::int64_t> indices(static_cast<std::size_t>(b.runs));
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<std::int64_t>(i);
  std::atomic<int> told{0};
  const std::vector<RunRow> one = run_many(b, indices, 1), two = run_many(b, indices, 2, [&](const RunRow&) { ++told; });
  EXPECT_EQ(told.load(), 12);
  EXPECT_EQ(dump(one), dump(two));
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].index, static_cast<std::int64_t>(i));
  // Reversed indices: each row the same, the summary the same.
  std::vector<std::int64_t> reversed(indices.rbegin(), indices.rend());
  std::vector<RunRow> back = run_many(b, reversed, 2);
  std::reverse(back.begin(), back.end());
  EXPECT_EQ(dump(back), dump(one));
  EXPECT_EQ(batch_summary(b, back).dump(), batch_summary(b, one).dump());

  const nlohmann::json s = batch_summary(b, one);
  const auto failed = std::count_if(one.begin(), one.end(), [](const RunRow& r) { return r.status == "failed"; });
  ASSERT_GT(failed, 0);
  ASSERT_LT(failed, 12);
  EXPECT_EQ(s["failed"], failed);
  EXPECT_EQ(s["metrics"]["final_position_error_m"]["count"], 12 - failed);
  std::int64_t close = 0;
  for (const RunRow& r : one) close += r.status != "failed" && r.metrics["final_position_error_m"].get<double>() < 0.01;
  EXPECT_EQ(s["success"]["close"]["successes"], close);
  EXPECT_EQ(s["success"]["close"]["runs"], 12 - failed);
  const RateSummary rate = rate_summary(close, 12 - failed);
  EXPECT_EQ(s["success"]["close"]["clopper_pearson_95"][0].get<double>(), rate.clopper_pearson_lo);
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::batch
