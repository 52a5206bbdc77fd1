// Tests of tools/batch/batch_statistics: quantiles as numpy computes them, moments, and the rate intervals against published values and their coverage.
#include "tools/batch/batch_statistics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/random_stream.h"

namespace ftasim::batch {
namespace {

TEST(BatchStatistics, QuantilesInterpolateBetweenOrderStatisticsAsNumpy) {
  // numpy.quantile([1, 2, 3, 4, 10], [0.05, 0.25, 0.5, 0.75, 0.95]) = 1.2, 2, 3, 4, 8.8
  const std::vector<double> x{10, 3, 1, 4, 2};
  const MetricSummary m = summarise(x);
  EXPECT_DOUBLE_EQ(m.q05, 1.2);
  EXPECT_DOUBLE_EQ(m.q25, 2.0);
  EXPECT_DOUBLE_EQ(m.q50, 3.0);
  EXPECT_DOUBLE_EQ(m.q75, 4.0);
  EXPECT_DOUBLE_EQ(m.q95, 8.8);
  EXPECT_EQ(m.count, 5);
  EXPECT_DOUBLE_EQ(m.mean, 4.0);
  EXPECT_DOUBLE_EQ(m.sd, std::sqrt(50.0 / 4.0));  // numpy.std(x, ddof=1)
  EXPECT_EQ(m.min, 1.0);
  EXPECT_EQ(m.max, 10.0);
  const MetricSummary one = summarise(std::vector<double>{2.5});
  EXPECT_EQ(one.sd, 0.0);
  EXPECT_EQ(one.q05, 2.5);
  EXPECT_EQ(one.q95, 2.5);
  EXPECT_THROW(summarise(std::vector<double>{}), std::invalid_argument);
}

TEST(BatchStatistics, TheSummaryDoesNotDependOnTheOrderOfTheRuns) {
  const std::vector<double> a{0.1, 0.7, 0.2, 1e10, -3.3}, b{1e10, -3.3, 0.2, 0.1, 0.7};
  const MetricSummary x = summarise(a), y = summarise(b);
  EXPECT_EQ(x.mean, y.mean);
  EXPECT_EQ(x.sd, y.sd);
}

// Published values: 5 of 10 gives Wilson [0.2366, 0.7634] and Clopper-Pearson [0.1871, 0.8129];
// 0 of 20 gives Clopper-Pearson [0, 0.1684] (the rule of three's exact form).
TEST(BatchStatistics, RateIntervalsMatchPublishedValues) {
  const RateSummary r = rate_summary(5, 10);
  EXPECT_DOUBLE_EQ(r.rate, 0.5);
  EXPECT_NEAR(r.wilson_lo, 0.2366, 5e-5);
  EXPECT_NEAR(r.wilson_hi, 0.7634, 5e-5);
  EXPECT_NEAR(r.clopper_pearson_lo, 0.1871, 5e-5);
  EXPECT_NEAR(r.clopper_pearson_hi, 0.8129, 5e-5);
  const RateSummary none = rate_summary(0, 20);
  EXPECT_EQ(none.clopper_pearson_lo, 0.0);
  EXPECT_NEAR(none.clopper_pearson_hi, 0.1684, 5e-5);
  EXPECT_EQ(none.wilson_lo, 0.0);
  const RateSummary all = rate_summary(20, 20);
  EXPECT_EQ(all.clopper_pearson_hi, 1.0);
  EXPECT_THROW(rate_summary(3, 2), std::invalid_argument);
}

// Coverage: over 4000 simulated batches of 40 runs at p = 0.8, the 95 % Clopper-Pearson interval
// holds p at least 95 % of the time (it is conservative), Wilson's close to 95 %.
TEST(BatchStatistics, TheIntervalsCoverTheTrueRate) {
  engine::RandomStream s(99, engine::RandomPurpose::BatchSample);
  const double p = 0.8;
  int cp = 0, wilson = 0;
  const int batches = 4000;
  for (int b = 0; b < batches; ++b) {
    int k = 0;
    for (int i = 0; i < 40; ++i) k += s.uniform() < p ? 1 : 0;
    const RateSummary r = rate_summary(k, 40);
    cp += r.clopper_pearson_lo <= p && p <= r.clopper_pearson_hi;
    wilson += r.wilson_lo <= p && p <= r.wilson_hi;
  }
  const double se = std::sqrt(0.95 * 0.05 / batches);
  EXPECT_GE(static_cast<double>(cp) / batches, 0.95 - 3 * se);
  EXPECT_NEAR(static_cast<double>(wilson) / batches, 0.95, 0.02);
}

}  // namespace
}  // namespace ftasim::batch
