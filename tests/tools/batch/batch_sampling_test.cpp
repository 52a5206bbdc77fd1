// Tests of tools/batch/batch_sampling: run seeds by counter, each distribution's draws against its moments and bounds, draws that never depend on the values before them.
#include "tools/batch/batch_sampling.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tools/batch/batch_statistics.h"

namespace ftasim::batch {
namespace {

std::vector<double> numbers(const Distribution& d, int n, std::uint64_t seed = 11) {
  engine::RandomStream s(seed, engine::RandomPurpose::BatchSample);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const Sample x = draw(d, s);
    out.push_back(std::holds_alternative<double>(x) ? std::get<double>(x) : static_cast<double>(std::get<std::int64_t>(x)));
  }
  return out;
}

TEST(BatchSampling, RunSeedsDependOnTheBatchSeedAndTheIndexOnly) {
  // The same run's seed whatever was drawn before it, and all different.
  EXPECT_EQ(run_seed(7, 123), run_seed(7, 123));
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 1000; ++i) seen.insert(run_seed(7, i));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_NE(run_seed(7, 5), run_seed(8, 5));
  // Draw i of the BatchRun stream, as docs/batch.md says.
  engine::RandomStream s(7, engine::RandomPurpose::BatchRun);
  for (std::uint64_t i = 0; i < 10; ++i) EXPECT_EQ(s.next_u64(), run_seed(7, i));
}

// 20 000 draws: the mean within four standard errors, the bounds kept.
TEST(BatchSampling, EachDistributionHasItsMomentsAndBounds) {
  const int n = 20000;
  const auto mean_near = [&](const std::vector<double>& x, double mean, double sd) {
    const MetricSummary m = summarise(x);
    EXPECT_NEAR(m.mean, mean, 4.0 * sd / std::sqrt(static_cast<double>(n)));
    EXPECT_NEAR(m.sd, sd, 0.03 * sd);
    return m;
  };
  {
    const MetricSummary m = mean_near(numbers(Uniform{2.0, 5.0}, n), 3.5, 3.0 / std::sqrt(12.0));
    EXPECT_GE(m.min, 2.0);
    EXPECT_LE(m.max, 5.0);
    // Its quantiles are the line from 2 to 5.
    EXPECT_NEAR(m.q25, 2.75, 0.05);
    EXPECT_NEAR(m.q95, 4.85, 0.05);
  }
  mean_near(numbers(Normal{1.0, 0.02}, n), 1.0, 0.02);
  {
    // Truncated to [0, inf) of a standard normal: the half-normal, mean sqrt(2/pi), sd sqrt(1 - 2/pi).
    const MetricSummary m = mean_near(numbers(TruncatedNormal{0.0, 1.0, 0.0, 1e9}, n), std::sqrt(2.0 / M_PI), std::sqrt(1.0 - 2.0 / M_PI));
    EXPECT_GE(m.min, 0.0);
  }
  {
    const std::vector<double> x = numbers(LogUniform{0.1, 10.0}, n);
    std::vector<double> logs;
    for (const double v : x) logs.push_back(std::log10(v));
    mean_near(logs, 0.0, 2.0 / std::sqrt(12.0));
  }
  {
    const std::vector<double> x = numbers(IntegerRange{-2, 3}, n);
    std::set<double> values(x.begin(), x.end());
    EXPECT_EQ(values, (std::set<double>{-2, -1, 0, 1, 2, 3}));
    mean_near(x, 0.5, std::sqrt(35.0 / 12.0));
  }
  {
    engine::RandomStream s(3, engine::RandomPurpose::BatchSample);
    std::map<std::string, int> counts;
    for (int i = 0; i < 3000; ++i) ++counts[std::get<std::string>(draw(Choice{{"off", "stuck", "degraded"}}, s))];
    for (const auto& [v, c] : counts) EXPECT_NEAR(c, 1000, 4.0 * std::sqrt(3000.0 * (1.0 / 3) * (2.0 / 3))) << v;
  }
}

// Each distribution draws a fixed number of words: what follows it in the list never changes
// with its value.
TEST(BatchSampling, EachDrawTakesAFixedNumberOfWords) {
  for (const Distribution& d : std::vector<Distribution>{Uniform{0, 1}, TruncatedNormal{0, 1, -0.1, 0.1}, LogUniform{1, 2}, Normal{0, 1}}) {
    for (std::uint64_t seed = 1; seed < 50; ++seed) {
      engine::RandomStream s(seed, engine::RandomPurpose::BatchSample);
      draw(d, s);
      EXPECT_EQ(s.draws(), std::holds_alternative<Normal>(d) ? 2u : 1u);
    }
  }
}

TEST(BatchSampling, ValuesAreWrittenInShortestRoundTripForm) {
  EXPECT_EQ(sample_text(Sample{0.1}), "0.1");
  EXPECT_EQ(sample_text(Sample{std::int64_t{-3}}), "-3");
  EXPECT_EQ(sample_text(Sample{std::string("stuck")}), "stuck");
}

}  // namespace
}  // namespace ftasim::batch
