// Batch randomness: run seeds by counter, and draws from the batch file's distributions (Boost.Math's normal quantile for the truncated normal).
#include "tools/batch/batch_sampling.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>
#include <nlohmann/json.hpp>

namespace ftasim::batch {

std::uint64_t run_seed(std::uint64_t batch_seed, std::uint64_t index) {
  return engine::RandomStream(batch_seed, engine::RandomPurpose::BatchRun, index).next_u64();
}

namespace {

// Uniform on (0, 1): never 0, so that logarithms and quantiles stay finite.
double open_uniform(engine::RandomStream& s) { return (static_cast<double>(s.next_u64() >> 11) + 0.5) * 0x1.0p-53; }

struct Drawer {
  engine::RandomStream& s;
  Sample operator()(const Uniform& d) const { return d.lo + (d.hi - d.lo) * s.uniform(); }
  Sample operator()(const Normal& d) const {
    // Box-Muller, the cosine of the pair: two words per value, whatever the value.
    const double u1 = open_uniform(s), u2 = s.uniform();
    return d.mean + d.sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  Sample operator()(const TruncatedNormal& d) const {
    // The inverse CDF on [F(lo), F(hi)]: exact, one word, never rejected (a rejection loop would
    // draw a number of words that depends on the values).
    const boost::math::normal_distribution<double> n(d.mean, d.sd);
    const double a = boost::math::cdf(n, d.lo), b = boost::math::cdf(n, d.hi);
    const double u = a + (b - a) * open_uniform(s);
    const double x = boost::math::quantile(n, std::clamp(u, std::nextafter(0.0, 1.0), std::nextafter(1.0, 0.0)));
    return std::clamp(x, d.lo, d.hi);
  }
  Sample operator()(const LogUniform& d) const { return std::exp(std::log(d.lo) + (std::log(d.hi) - std::log(d.lo)) * s.uniform()); }
  Sample operator()(const IntegerRange& d) const {
    const auto span = static_cast<std::uint64_t>(d.hi - d.lo) + 1;  // hi - lo < 2^63 (the loader's bounds)
    return d.lo + static_cast<std::int64_t>(s.below(span));
  }
  Sample operator()(const Choice& d) const {
    if (d.values.empty()) throw std::invalid_argument("a choice of no values");
    return d.values[static_cast<std::size_t>(s.below(d.values.size()))];
  }
};

}  // namespace

Sample draw(const Distribution& d, engine::RandomStream& stream) { return std::visit(Drawer{stream}, d); }

std::string sample_text(const Sample& s) {
  if (const double* x = std::get_if<double>(&s)) return nlohmann::json(*x).dump();
  if (const std::int64_t* i = std::get_if<std::int64_t>(&s)) return std::to_string(*i);
  return std::get<std::string>(s);
}

}  // namespace ftasim::batch
