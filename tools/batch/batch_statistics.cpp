// Batch statistics: moments and numpy-style quantiles; Wilson and Clopper-Pearson intervals (Boost.Math's normal and beta quantiles).
#include "tools/batch/batch_statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/normal.hpp>

namespace ftasim::batch {

double quantile(std::span<const double> sorted, double q) {
  if (sorted.empty()) throw std::invalid_argument("a quantile of no values");
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

MetricSummary summarise(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("a summary of no values");
  std::vector<double> x(values.begin(), values.end());
  std::sort(x.begin(), x.end());
  MetricSummary m;
  m.count = static_cast<std::int64_t>(x.size());
  // Summed in sorted order: the same values give the same bits in any run order.
  double sum = 0.0;
  for (const double v : x) sum += v;
  m.mean = sum / static_cast<double>(x.size());
  double squares = 0.0;
  for (const double v : x) squares += (v - m.mean) * (v - m.mean);
  m.sd = x.size() > 1 ? std::sqrt(squares / static_cast<double>(x.size() - 1)) : 0.0;
  m.min = x.front();
  m.max = x.back();
  m.q05 = quantile(x, 0.05);
  m.q25 = quantile(x, 0.25);
  m.q50 = quantile(x, 0.50);
  m.q75 = quantile(x, 0.75);
  m.q95 = quantile(x, 0.95);
  return m;
}

RateSummary rate_summary(std::int64_t k, std::int64_t n, double confidence) {
  if (n < 1 || k < 0 || k > n) throw std::invalid_argument("a rate needs 0 <= successes <= runs and runs >= 1");
  RateSummary r;
  r.successes = k;
  r.runs = n;
  const double nd = static_cast<double>(n), p = static_cast<double>(k) / nd, alpha = 1.0 - confidence;
  r.rate = p;
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(), 1.0 - alpha / 2.0);
  const double centre = (p + z * z / (2.0 * nd)) / (1.0 + z * z / nd);
  const double half = z / (1.0 + z * z / nd) * std::sqrt(p * (1.0 - p) / nd + z * z / (4.0 * nd * nd));
  r.wilson_lo = std::max(0.0, centre - half);
  r.wilson_hi = std::min(1.0, centre + half);
  const double kd = static_cast<double>(k);
  r.clopper_pearson_lo = k == 0 ? 0.0 : boost::math::quantile(boost::math::beta_distribution<double>(kd, nd - kd + 1.0), alpha / 2.0);
  r.clopper_pearson_hi = k == n ? 1.0 : boost::math::quantile(boost::math::beta_distribution<double>(kd + 1.0, nd - kd), 1.0 - alpha / 2.0);
  return r;
}

}  // namespace ftasim::batch
