// Many batch runs at once on TBB (each single-threaded inside), their rows in index order, and the batch's summary of them.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/batch/batch_flight.h"

namespace ftasim::batch {

// Runs `indices` on `threads` TBB workers (a run per task, taken as workers free up), each
// flown by fly_run; the rows in the order of `indices`, the same for any thread count.
// `on_done` (optional) is told of each finished row, from the worker that flew it.
std::vector<RunRow> run_many(const BatchFile& batch, const std::vector<std::int64_t>& indices, int threads,
                             const std::function<void(const RunRow&)>& on_done = {});

// batch_summary.json's content (docs/batch.md): the runs, how many failed; per metric of numbers
// (its finite values among the runs that flew) count, mean, sd, min, max and quantiles; per
// criterion its rate over the runs that flew with the Wilson and Clopper-Pearson intervals.
// Depends on the rows' content only, not their order.
nlohmann::json batch_summary(const BatchFile& batch, const std::vector<RunRow>& rows);

}  // namespace ftasim::batch
