// The batch file (`format: ftasim-batch/1`, docs/batch.md): a base scenario, the values to draw and where they go, the runs, the metrics and the success criteria.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/scenario.h"
#include "tools/batch/batch_sampling.h"
#include "tools/batch/key_path.h"
#include "tools/batch/success_expression.h"

namespace ftasim::batch {

inline constexpr const char* kBatchFormat = "ftasim-batch/1";

// One `vary` entry: the key path (with [*] where every entry of a list gets its own draw) and
// its distribution.
struct Varied {
  std::string key_text;
  KeyPath key;
  Distribution distribution;
};

struct SuccessCriterion {
  std::string name;
  SuccessExpression expression;
};

struct BatchFile {
  std::string source;          // the batch file as named
  std::string scenario_path;   // the base scenario: relative paths from the batch file's folder
  scenario::Scenario base;     // loaded, checked
  std::int64_t runs = 1;
  std::uint64_t seed = 1;      // the batch's: run i's seed is run_seed(seed, i)
  std::vector<Varied> vary;    // in the file's order: the order of the draws
  std::vector<std::string> metrics;
  std::vector<SuccessCriterion> success;
};

// Reads and checks a batch file: one ScenarioError (file:line:column: key: message) for the
// first problem, the base scenario's own errors naming that file.
BatchFile load_batch_file(const std::string& path);
BatchFile parse_batch_file(const std::string& yaml_text, const std::string& source_name);

}  // namespace ftasim::batch
