// A batch run flown: inputs, planning when the scenario has a goal, the flight, then summary.json's keys as metrics and each criterion on them.
#include "tools/batch/batch_flight.h"

#include <fmt/core.h>

#include "engine/recorder.h"
#include "engine/simulation.h"
#include "tools/batch/batch_run.h"
#include "tools/plan/scenario_plan.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::batch {

RunRow fly_run(const BatchFile& batch, std::int64_t index) {
  RunRow row;
  row.index = index;
  row.seed = run_seed(batch.seed, static_cast<std::uint64_t>(index));
  try {
    const RunInputs in = run_inputs(batch, index);
    for (const auto& [key, value] : in.values) {
      if (const double* x = std::get_if<double>(&value)) row.values[key] = *x;
      else if (const std::int64_t* i = std::get_if<std::int64_t>(&value)) row.values[key] = *i;
      else row.values[key] = std::get<std::string>(value);
    }
    scenario::Scenario flown = in.scenario;
    if (flown.assembly.goal) {
      const plan::PlannedScenario planned = plan::plan_scenario(flown);
      if (!planned.plan.planned) {
        row.status = "failed";
        row.reason = "no plan: " + planned.plan.why;
        return row;
      }
      flown = planned.scripted;
    }
    engine::Simulation sim(flown, 1);
    while (!sim.finished()) sim.step();
    const nlohmann::json summary = engine::run_summary(sim);
    row.status = summary["status"].get<std::string>();
    for (const std::string& m : batch.metrics) row.metrics[m] = summary.contains(m) ? summary[m] : nlohmann::json(nullptr);
    for (const SuccessCriterion& c : batch.success) row.success[c.name] = c.expression.holds(row.metrics);
    row.state_hash = sim.state_hash();
  } catch (const scenario::ScenarioError& e) {
    row.status = "failed";
    row.reason = e.what();
  } catch (const std::exception& e) {
    row.status = "failed";
    row.reason = fmt::format("the run stopped: {}", e.what());
  }
  return row;
}

nlohmann::json row_json(const RunRow& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["seed"] = r.seed;
  j["values"] = r.values;
  j["metrics"] = r.metrics;
  j["success"] = r.success;
  j["status"] = r.status;
  if (!r.reason.empty()) j["reason"] = r.reason;
  if (r.status != "failed") j["state_hash"] = fmt::format("{:016x}", r.state_hash);
  return j;
}

}  // namespace ftasim::batch
