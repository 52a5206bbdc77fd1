// One batch run flown: its inputs drawn, the scenario planned (a self-assembly) and flown on one thread, its row: the values, the metrics, each criterion, the status and the final state's hash.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/batch/batch_file.h"

namespace ftasim::batch {

// What a run gives (runs.jsonl's row, docs/batch.md): `status` is the flight's (summary.json's
// word), or "failed" with `reason` when its inputs do not fit their keys, it has no plan, or
// it throws; a failed run has no metrics and no hash.
struct RunRow {
  std::int64_t index = 0;
  std::uint64_t seed = 0;
  nlohmann::json values = nlohmann::json::object();   // by concrete key path
  nlohmann::json metrics = nlohmann::json::object();  // by the batch's metric names (null: the summary has none)
  nlohmann::json success = nlohmann::json::object();  // by criterion: true or false
  std::string status, reason;
  std::uint64_t state_hash = 0;
};

// The run flown from scratch, single-threaded: the same row for the same batch and index on any
// machine, thread count or order of runs.
RunRow fly_run(const BatchFile& batch, std::int64_t index);

// The row as one compact JSON object (keys sorted; the hash as 16 hex digits).
nlohmann::json row_json(const RunRow& row);

}  // namespace ftasim::batch
