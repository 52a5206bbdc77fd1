// A self-assembly scenario planned: the problem the planner is given, the scripted scenario its plan flies, and plan.json.
#pragma once

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/scenario.h"
#include "planning/assembly_plan.h"

namespace ftasim::plan {

// What the planner is given for a scenario with assembly.goal: the modules of `initial` as
// candidates (a fixed first_module pins that entry to that slot), the planning settings.
planning::AssemblyProblem assembly_problem(const scenario::Scenario& s);

struct PlannedScenario {
  planning::AssemblyPlan plan;
  // The ordinary scripted scenario that flies the plan (no goal: each entry's slot assigned, its
  // flights as waypoints of a spline path); valid only when plan.planned.
  scenario::Scenario scripted;
  int spares_used = 0;  // modules with known faults the plan left out for a spare
};

// The modules a `scatter:` draws from the scenario's seed (docs/scenarios.md), in draw order:
// each free, its heading uniform, resting on the ground or at its drawn height. Throws
// std::runtime_error when they do not fit.
std::vector<scenario::InitialBody> scatter_modules(const scenario::Scenario& s);

// Plans the scenario (which has assembly.goal; a scatter is drawn first). The scripted scenario
// gives the modules the plan leaves out (spares) the ids after the target's, in the order
// listed, and no waypoints: each stays where it started.
// `check_point`: called before each transfer is planned (it may throw to stop the planning).
PlannedScenario plan_scenario(const scenario::Scenario& s, const std::function<void()>& check_point = {});

// plan.json: the assignment with its costs, the schedule, every flight's timed knots with its
// planner, iterations and length, and the predicted assembly time.
nlohmann::json plan_json(const scenario::Scenario& s, const PlannedScenario& p);

// What a self-assembly run's summary.json adds from its plan: predicted_assembly_time_s, and
// spares_used (modules with known faults that the plan left out, a spare flying in their place).
nlohmann::json plan_summary(const PlannedScenario& p);

}  // namespace ftasim::plan
