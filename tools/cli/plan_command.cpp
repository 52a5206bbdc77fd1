// `ftasim plan SCEN --out DIR`: plans a self-assembly scenario and writes plan.json and planned.yaml, an ordinary scripted scenario that flies the plan.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "engine/printable_text.h"
#include "engine/staged_file.h"
#include "tools/cli/commands.h"
#include "tools/output/output_folder.h"
#include "tools/plan/scenario_plan.h"
#include "tools/scenario/scenario_error.h"
#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"
#include "tools/scenario/yaml_reader.h"

namespace ftasim::cli {

namespace {

struct PlanOptions {
  std::string scenario_path;
  std::string out_dir;
  std::optional<std::string> seed;
};

int plan(const PlanOptions& o) {
  std::optional<std::uint64_t> seed;
  if (o.seed && !(seed = scenario::parse_seed_text(*o.seed))) {
    std::cerr << engine::printable("ftasim: --seed: " + scenario::seed_error_message(*o.seed)) << '\n';
    return kExitBadInput;
  }
  scenario::Scenario s = scenario::load_scenario(o.scenario_path);
  if (seed) s.sim.seed = *seed;
  if (!s.assembly.goal) {
    std::cerr << engine::printable(fmt::format("ftasim plan: {}: assembly.goal: missing, so there is nothing to plan (a scenario "
                                               "with a goal lists modules the planner assembles there)",
                                               o.scenario_path))
              << '\n';
    return kExitBadInput;
  }
  if (const auto problem = output::output_folder_problem(o.out_dir)) {
    std::cerr << engine::printable(fmt::format("ftasim: --out {}: {}", scenario::quote(o.out_dir), *problem)) << '\n';
    return kExitBadInput;
  }
  const plan::PlannedScenario planned = plan::plan_scenario(s);
  if (!planned.plan.planned) {
    std::cerr << engine::printable(fmt::format("ftasim plan: {}: no plan: {}", o.scenario_path, planned.plan.why)) << '\n';
    return kExitFailure;
  }
  // Both files staged, then committed: a reader finds both or neither new.
  std::filesystem::create_directories(o.out_dir);
  const std::filesystem::path dir(o.out_dir);
  engine::StagedFile plan_file((dir / "plan.json").string()), planned_file((dir / "planned.yaml").string());
  plan_file.write(plan::plan_json(s, planned).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  planned_file.write(scenario::resolved_yaml(planned.scripted));
  plan_file.commit();
  planned_file.commit();
  std::size_t ompl = 0;
  for (const auto& f : planned.plan.flights) ompl += f.planner == "rrtconnect" || f.planner == "rrtstar";
  fmt::print("ftasim plan: {}: {} modules into a level-{} assembly, {} flights ({} round obstacles or others), "
             "predicted assembly time {:.2f} s\n",
             engine::printable(s.name), 1 << (2 * s.assembly.level), s.assembly.level, planned.plan.flights.size(), ompl,
             planned.plan.predicted_assembly_time_s);
  fmt::print("outputs in {}/: plan.json planned.yaml\n", engine::printable(o.out_dir));
  return kExitOk;
}

}  // namespace

void add_plan_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "plan a self-assembly scenario (assembly.goal): plan.json and planned.yaml");
  cmd->add_option("scenario", options->scenario_path, "scenario file (YAML, format ftasim/1) with assembly.goal")->required();
  cmd->add_option("--out", options->out_dir, "output folder for plan.json and planned.yaml")->required();
  cmd->add_option("--seed", options->seed, "random seed (0 to 2^64-1), overrides sim.seed");
  cmd->callback([&action, options] { action = [options] { return plan(*options); }; });
}

}  // namespace ftasim::cli
