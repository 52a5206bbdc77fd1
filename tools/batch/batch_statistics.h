// A batch's statistics: each metric's moments and quantiles, each success criterion's rate with its Wilson and Clopper-Pearson intervals.
#pragma once

#include <cstdint>
#include <span>

namespace ftasim::batch {

struct MetricSummary {
  std::int64_t count = 0;
  double mean = 0.0;
  double sd = 0.0;  // the sample standard deviation (n - 1 in the denominator; 0 for one value)
  double min = 0.0, max = 0.0;
  double q05 = 0.0, q25 = 0.0, q50 = 0.0, q75 = 0.0, q95 = 0.0;
};

// Of finite values (at least one). Quantiles by linear interpolation between order statistics,
// numpy's default: h = (n - 1) q, x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
MetricSummary summarise(std::span<const double> values);
double quantile(std::span<const double> sorted, double q);

// A success rate of k in n (n >= 1) with 95 % intervals: Wilson's score interval and the exact
// Clopper-Pearson one (beta quantiles, Boost.Math).
struct RateSummary {
  std::int64_t successes = 0, runs = 0;
  double rate = 0.0;
  double wilson_lo = 0.0, wilson_hi = 1.0;
  double clopper_pearson_lo = 0.0, clopper_pearson_hi = 1.0;
};
RateSummary rate_summary(std::int64_t successes, std::int64_t runs, double confidence = 0.95);

}  // namespace ftasim::batch
