// The batch runner: one TBB task per run into its own slot (so the rows' order is the indices'), and the summary from the rows alone.
#include "tools/batch/batch_runner.h"

#include <algorithm>
#include <cmath>

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "tools/batch/batch_statistics.h"

namespace ftasim::batch {

std::vector<RunRow> run_many(const BatchFile& batch, const std::vector<std::int64_t>& indices, int threads,
                             const std::function<void(const RunRow&)>& on_done) {
  std::vector<RunRow> rows(indices.size());
  oneapi::tbb::task_arena arena(std::max(1, threads));
  arena.execute([&] {
    // Grain 1: runs differ in length, so each is its own task and free workers take the next.
    oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, indices.size(), 1),
                              [&](const oneapi::tbb::blocked_range<std::size_t>& r) {
                                for (std::size_t k = r.begin(); k != r.end(); ++k) {
                                  rows[k] = fly_run(batch, indices[k]);
                                  if (on_done) on_done(rows[k]);
                                }
                              },
                              oneapi::tbb::simple_partitioner());
  });
  return rows;
}

nlohmann::json batch_summary(const BatchFile& batch, const std::vector<RunRow>& rows) {
  std::vector<const RunRow*> flown;
  for (const RunRow& r : rows)
    if (r.status != "failed") flown.push_back(&r);
  nlohmann::json j;
  j["batch"] = batch.source;
  j["scenario"] = batch.scenario_path;
  j["seed"] = batch.seed;
  j["runs"] = rows.size();
  j["failed"] = rows.size() - flown.size();
  nlohmann::json metrics = nlohmann::json::object();
  for (const std::string& m : batch.metrics) {
    std::vector<double> values;
    for (const RunRow* r : flown) {
      const nlohmann::json& v = r->metrics.contains(m) ? r->metrics.at(m) : nlohmann::json();
      if (v.is_number() && std::isfinite(v.get<double>())) values.push_back(v.get<double>());
      else if (v.is_boolean()) values.push_back(v.get<bool>() ? 1.0 : 0.0);
    }
    if (values.empty()) {
      metrics[m] = {{"count", 0}};
      continue;
    }
    const MetricSummary s = summarise(values);
    metrics[m] = {{"count", s.count}, {"mean", s.mean}, {"sd", s.sd},   {"min", s.min}, {"max", s.max},
                  {"q05", s.q05},     {"q25", s.q25},   {"q50", s.q50}, {"q75", s.q75}, {"q95", s.q95}};
  }
  j["metrics"] = metrics;
  nlohmann::json success = nlohmann::json::object();
  for (const SuccessCriterion& c : batch.success) {
    std::int64_t k = 0;
    for (const RunRow* r : flown) k += r->success.value(c.name, false) ? 1 : 0;
    if (flown.empty()) {
      success[c.name] = {{"runs", 0}};
      continue;
    }
    const RateSummary s = rate_summary(k, static_cast<std::int64_t>(flown.size()));
    success[c.name] = {{"expression", c.expression.text()}, {"successes", s.successes},      {"runs", s.runs},
                       {"rate", s.rate},                    {"wilson_95", {s.wilson_lo, s.wilson_hi}},
                       {"clopper_pearson_95", {s.clopper_pearson_lo, s.clopper_pearson_hi}}};
  }
  j["success"] = success;
  return j;
}

}  // namespace ftasim::batch
