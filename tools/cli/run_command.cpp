// `ftasim run SCENARIO`: loads and validates a scenario, flies it and writes the run's outputs.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <charconv>
#include <cmath>
#include <optional>
#include <variant>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "engine/recorder.h"
#include "engine/input_file.h"
#include "engine/simulation.h"
#include "engine/staged_file.h"
#include "engine/printable_text.h"
#include "tools/cli/commands.h"
#include "tools/cli/interrupt.h"
#include "tools/cli/run_profile.h"
#include "tools/cli/run_progress.h"
#include "tools/output/json_eigen.h"
#include "tools/output/output_folder.h"
#include "engine/scenario.h"
#include "tools/plan/scenario_plan.h"
#include "tools/scenario/scenario_digest.h"
#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"
#include "tools/cli/thread_count.h"
#include "tools/scenario/yaml_reader.h"

namespace ftasim::cli {

namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string scenario_path;
  std::optional<std::string> out_dir;
  std::optional<std::string> seed;  // read by the rules of sim.seed (scenario::parse_seed_text)
  bool profile = false;
  std::optional<std::string> threads;  // read by parse_thread_count; default all cores
  std::optional<std::string> save_state_at;  // seconds, as text (save_step_of)
  std::optional<std::string> state_out;
  std::optional<std::string> from_state;
};

// A state file is read whole: a level-5 assembly resting on the ground saves about 1 MB.
constexpr std::uint64_t kMaxStateBytes = 1ull << 30;

// --save-state-at: a finite number of seconds from 0 (the start) to before the end of the run,
// as the step round(T / dt); or why not, in words that follow "--save-state-at T: ".
std::variant<std::int64_t, std::string> save_step_of(const std::string& text, const scenario::Scenario& s) {
  double t = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, t, std::chars_format::general);
  if (text.empty() || error != std::errc() || stop != end || !std::isfinite(t) || t < 0)
    return std::string("expected a time in seconds, 0 or more");
  const std::int64_t step = std::llround(t * s.sim.physics_rate_hz);
  const std::int64_t last = std::llround(s.sim.duration_s * s.sim.physics_rate_hz);
  if (step >= last)
    return fmt::format("at or after the run's end (sim.duration_s {:.9g} s): a state to continue from must come before it",
                       s.sim.duration_s);
  return step;
}

// What the scenario compiles to: the target assembly with its payloads, as the engine will fly it.
nlohmann::json model_summary(const scenario::Scenario& s) {
  std::vector<assembly::VertexMass> payloads;
  double payload_kg = 0.0;
  for (const auto& p : s.payloads) {
    payloads.push_back({assembly::ModuleId{p.module}, p.vertex - 1, p.mass_kg});
    payload_kg += p.mass_kg;
  }
  const assembly::AssemblyMass am = assembly::assembly_mass(s.module, s.assembly.level, payloads);
  nlohmann::json j;
  j["scenario"] = s.name;
  j["source"] = s.source;
  j["seed"] = s.sim.seed;
  j["level"] = s.assembly.level;
  j["representation"] = s.assembly.representation == scenario::Representation::Links ? "links" : "collapsed";
  j["modules"] = am.modules;
  j["rotors"] = 4 * am.modules;
  j["ports"] = assembly::assembly_ports(s.assembly.level).size();
  j["bodies_at_start"] = s.initial.size();
  j["latch"] = am.latch;
  j["payload_kg"] = payload_kg;
  j["mass_kg"] = am.total.mass_kg;
  j["com_m"] = output::vector_json(am.total.com_m);
  j["inertia_kgm2"] = output::matrix_json(am.total.inertia_kgm2);
  return j;
}

int run(const RunOptions& o) {
  catch_interrupts();  // from here a signal stops the run at the next step, leaving the folder as it was
  std::optional<std::uint64_t> seed;
  if (o.seed && !(seed = scenario::parse_seed_text(*o.seed))) {
    std::cerr << engine::printable("ftasim: --seed: " + scenario::seed_error_message(*o.seed)) << '\n';
    return kExitBadInput;
  }
  scenario::Scenario loaded = scenario::load_scenario(o.scenario_path);
  if (seed) loaded.sim.seed = *seed;
  // A self-assembly is planned first, then its plan flies (planned.yaml: the same flight).
  std::optional<plan::PlannedScenario> planned;
  if (loaded.assembly.goal) {
    planned = plan::plan_scenario(loaded, [] { stop_if_interrupted(); });  // Ctrl-C stops the planning too
    if (!planned->plan.planned) {
      std::cerr << engine::printable(fmt::format("ftasim run: {}: no plan: {}", o.scenario_path, planned->plan.why)) << '\n';
      return kExitFailure;
    }
  }
  scenario::Scenario& s = planned ? planned->scripted : loaded;
  std::optional<int> threads = default_thread_count();
  if (o.threads && !(threads = parse_thread_count(*o.threads))) {
    std::cerr << engine::printable("ftasim: --threads: " + thread_count_error(*o.threads)) << '\n';
    return kExitBadInput;
  }
  // Saving a state: when, and where (the file is staged now, committed with the run's outputs).
  std::optional<std::int64_t> save_step;
  if (o.save_state_at.has_value() != o.state_out.has_value()) {
    std::cerr << (o.state_out ? "ftasim: --state-out needs --save-state-at T (when to save)\n"
                              : "ftasim: --save-state-at needs --state-out FILE (where to save)\n");
    return kExitBadInput;
  }
  if (o.save_state_at) {
    const auto step = save_step_of(*o.save_state_at, s);
    if (const auto* why = std::get_if<std::string>(&step)) {
      std::cerr << engine::printable(fmt::format("ftasim: --save-state-at {}: {}", *o.save_state_at, *why)) << '\n';
      return kExitBadInput;
    }
    save_step = std::get<std::int64_t>(step);
  }
  if (o.state_out) {
    const fs::path target(*o.state_out);
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    const char* problem = nullptr;
    if (target.filename().empty() || fs::is_directory(target, ec)) problem = "is a folder, not a file";
    else if (!fs::is_directory(folder, ec)) problem = "its folder does not exist";
    if (problem) {
      std::cerr << engine::printable(fmt::format("ftasim: --state-out {}: {}", scenario::quote(*o.state_out), problem)) << '\n';
      return kExitBadInput;
    }
  }
  std::string saved_state;
  if (o.from_state) {
    if (const auto problem = engine::read_regular_file(*o.from_state, saved_state, kMaxStateBytes, "a state file")) {
      std::cerr << engine::printable(fmt::format("ftasim: --from-state {}: {}", *o.from_state, problem->words)) << '\n';
      return kExitBadInput;
    }
  }
  const std::string dir = o.out_dir.value_or(s.outputs.dir);
  if (const auto problem = output::output_folder_problem(dir)) {
    const std::string flag = o.out_dir ? "--out" : s.source + ": outputs.dir";
    std::cerr << engine::printable(fmt::format("ftasim: {} {}: {}", flag, scenario::quote(dir), *problem)) << '\n';
    return kExitBadInput;
  }
  // Everything is computed before the first byte is written: a rejected scenario leaves no outputs.
  const std::string resolved = scenario::resolved_yaml(loaded);
  const std::string model =
      model_summary(s).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const engine::ScenarioSections sections = scenario::scenario_sections(s);
  std::unique_ptr<engine::Simulation> flight;
  if (o.from_state) {
    try {
      flight = std::make_unique<engine::Simulation>(s, saved_state, sections, *threads);
    } catch (const engine::StateFileError& e) {
      std::cerr << engine::printable(fmt::format("ftasim: --from-state {}: cannot continue from it: {}", *o.from_state, e.what()))
                << '\n';
      return kExitBadInput;
    }
    if (save_step && *save_step < flight->steps()) {
      std::cerr << engine::printable(fmt::format("ftasim: --save-state-at {}: before the state's time {:.9g} s",
                                                 *o.save_state_at, flight->time_s()))
                << '\n';
      return kExitBadInput;
    }
  } else {
    flight = std::make_unique<engine::Simulation>(s, *threads);
  }
  engine::Simulation& sim = *flight;
  // Staged before the flight: a state file that cannot be written fails the run before it starts.
  std::unique_ptr<engine::StagedFile> state_file;
  if (o.state_out) state_file = std::make_unique<engine::StagedFile>(*o.state_out);
  stop_if_interrupted();
  fmt::print("ftasim run: {} (seed {}): {}-assembly, {} rotors, {} s at {} Hz{}\n", engine::printable(s.name), s.sim.seed,
             s.assembly.level, sim.rotors().size(), s.sim.duration_s,
             s.sim.physics_rate_hz,
             o.from_state ? fmt::format(", continued from {} at {:.9g} s", engine::printable(*o.from_state), sim.time_s()) : "");
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  engine::RunRecorder recorder(dir, sim);
  std::string state;  // the saved state, once its step is reached (after its record: the totals count it)
  const auto save_if_due = [&] {
    if (save_step && sim.steps() == *save_step) state = sim.save_state(sections, recorder.latch_totals());
  };
  recorder.add_file("scenario.resolved.yaml", resolved);
  recorder.add_file("model.json", model);
  if (planned) {
    recorder.add_file("plan.json", plan::plan_json(loaded, *planned).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    recorder.add_file("planned.yaml", scenario::resolved_yaml(s));
  }
  // A run's first row is its start; a continued run's, the state's time if a row falls there
  // (the rows after it are those the saved run wrote).
  if (!o.from_state || sim.record_due()) recorder.record(sim);
  recorder.events(sim);
  save_if_due();
  RunProgress progress(s.sim.duration_s);
  engine::StageProfile recording;  // the record stage: the simulation times only its own stages
  while (!sim.finished()) {
    stop_if_interrupted();
    sim.step();
    const bool due = sim.record_due() || sim.finished();
    {
      const engine::StageTimer timer(recording, engine::Stage::Record);
      // Events first: they are stamped at the step's start (or its end), the frame at its end.
      recorder.events(sim);
      if (due) recorder.record(sim);
    }
    if (due) progress.update(sim.time_s());
    save_if_due();
  }
  progress.clear();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The clock's readings go to profile.json alone, and only once the run is complete.
  nlohmann::json profile;
  if (o.profile) {
    engine::StageProfile stages = sim.profile();
    stages.add(recording);
    profile = run_profile(sim, stages, wall_s);
    recorder.add_file(std::string(engine::kProfileOutputName),
                      profile.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  }
  stop_if_interrupted();
  nlohmann::json summary;
  {
    const InterruptsHeld held;  // the renames that commit the run are not cut short
    summary = recorder.finish(sim, planned ? plan::plan_summary(*planned) : nlohmann::json::object());
  }
  if (state_file) {
    if (state.empty()) {
      // The flight ended (a crash, lost control) before the step: the outputs stand, no state.
      std::cerr << engine::printable(fmt::format("ftasim: --save-state-at {}: the run ended at {:.9g} s ({}), before it: no state saved",
                                                 *o.save_state_at, sim.time_s(), engine::status_name(sim.status())))
                << '\n';
      return kExitFailure;
    }
    const InterruptsHeld held;
    state_file->write(state);
    state_file->commit();
    fmt::print("state at {:.9g} s in {}\n", static_cast<double>(*save_step) / s.sim.physics_rate_hz, engine::printable(*o.state_out));
  }
  fmt::print("status {} after {:.9g} s: position error {:.4f} m, max tilt {:.2f} deg\n", summary["status"].get<std::string>(),
             sim.time_s(), summary["final_position_error_m"].get<double>(), summary["max_tilt_deg"].get<double>());
  fmt::print("outputs in {}/: summary.json timeseries.csv events.jsonl replay.ftr scenario.resolved.yaml model.json{}{}{}\n",
             engine::printable(dir), planned ? " plan.json planned.yaml" : "", sim.scenario().outputs.latch_loads ? " latch_loads.csv" : "",
             o.profile ? " profile.json" : "");
  if (o.profile) fmt::print("{}", profile_table(profile));
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "run a scenario file and write its outputs");
  cmd->add_option("scenario", options->scenario_path, "scenario file (YAML, format ftasim/1)")->required();
  cmd->add_option("--out", options->out_dir, "output folder (default: the scenario's outputs.dir)");
  cmd->add_flag("--profile", options->profile,
                "write the run's wall times to profile.json and print the time spent in each stage");
  // Taken as text: CLI11's own conversion wraps "-3", takes "0x10" and clamps 2^64.
  cmd->add_option("--seed", options->seed, "random seed (0 to 2^64-1), overrides sim.seed");
  cmd->add_option("--threads", options->threads,
                  "threads of the stepper's parallel stages, 1 to 256 (default: all cores); outputs do not depend on it");
  cmd->add_option("--save-state-at", options->save_state_at,
                  "save the whole state after the step at this time, s (with --state-out), to continue from later");
  cmd->add_option("--state-out", options->state_out, "the state file --save-state-at writes");
  cmd->add_option("--from-state", options->from_state,
                  "continue from a state file of this scenario (sim.duration_s and sim.seed may differ)");
  cmd->callback([&action, options] { action = [options] { return run(*options); }; });
}

}  // namespace ftasim::cli
