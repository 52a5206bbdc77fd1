// A batch's randomness: each run's seed from the batch's seed and the run's index alone, and the distributions its values are drawn from.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "engine/random_stream.h"

namespace ftasim::batch {

// Run i's seed: draw i of the batch seed's BatchRun stream (engine/random_stream.h). Counter-based:
// it depends on the batch seed and i only, so a run is re-run on its own with the same seed
// whatever the thread count, shard or rank.
std::uint64_t run_seed(std::uint64_t batch_seed, std::uint64_t index);

// The distributions a batch file draws a value from (docs/batch.md). Each draws a fixed number
// of words from the run's BatchSample stream in the batch file's order, so that adding a value
// to the end of the list never changes the earlier ones.
struct Uniform {
  double lo = 0.0, hi = 1.0;  // [lo, hi]
};
struct Normal {
  double mean = 0.0, sd = 1.0;
};
struct TruncatedNormal {
  double mean = 0.0, sd = 1.0, lo = -1.0, hi = 1.0;  // the normal conditioned on [lo, hi]
};
struct LogUniform {
  double lo = 1.0, hi = 10.0;  // log x uniform on [log lo, log hi], 0 < lo <= hi
};
struct IntegerRange {
  std::int64_t lo = 0, hi = 1;  // each of lo..hi (both included) equally likely
};
struct Choice {
  std::vector<std::string> values;  // each equally likely: YAML scalars as written
};
using Distribution = std::variant<Uniform, Normal, TruncatedNormal, LogUniform, IntegerRange, Choice>;

// A drawn value: a number (the continuous ones), an integer, or one of a choice's scalars.
using Sample = std::variant<double, std::int64_t, std::string>;

// One value from `d`, drawing one word (uniform, log-uniform, truncated normal: by the inverse of
// its CDF, so no draw is rejected), two (normal: Box-Muller's first of the pair) or the exact
// integer draw of RandomStream::below (integer range, choice).
Sample draw(const Distribution& d, engine::RandomStream& stream);

// A YAML scalar of the value, in shortest round-trip form (numbers as nlohmann::json prints them).
std::string sample_text(const Sample& s);

}  // namespace ftasim::batch
