// `ftasim bench hover|free|merge|state` (and render, faults): scene-level flight timings of ftasim and of the MuJoCo baseline of the same scene, and merge timings.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "assembly/ids.h"
#include "engine/simulation.h"
#include "engine/stage_profile.h"
#include "tools/cli/thread_count.h"
#include "tools/bench/hover_bench.h"
#include "tools/scenario/scenario_digest.h"
#include "tools/bench/mujoco_scene.h"
#include "tools/bench/faults_bench.h"
#include "tools/bench/loads_bench.h"
#include "tools/bench/render_bench.h"
#include "tools/cli/commands.h"

namespace ftasim::cli {

namespace {

using nlohmann::json;

struct BenchOptions {
  int level = 0;                             // hover
  std::string representation = "collapsed";  // hover
  int modules = 1;                           // free
  double seconds = 5.0;
  int repeat = 1;
  bool json = false;
  bool no_mujoco = false;
  std::string mujoco_ground = "plane";
  int thread_count = cli::default_thread_count();  // ftasim's stepper (the MuJoCo baseline is single-threaded)
};

// The fastest of several runs of one simulator, with what was measured alongside it; build_s is
// the fastest build. Other work on the machine only ever slows a run down.
struct Best {
  std::optional<bench::FlightTiming> timing;
  engine::StageProfile profile;  // ftasim
  double physics_s = 0;          // mujoco: inside mj_step

  void offer(const bench::FlightTiming& t, const engine::StageProfile& p, double physics) {
    const double build_s = timing ? std::min(timing->build_s, t.build_s) : t.build_s;
    if (!timing || t.wall_s < timing->wall_s) {
      timing = t;
      profile = p;
      physics_s = physics;
    }
    timing->build_s = build_s;
  }
};

void put_timing(json& j, const std::string& prefix, const bench::FlightTiming& t) {
  j[prefix + "build_s"] = t.build_s;
  j[prefix + "wall_s"] = t.wall_s;
  j[prefix + "steps_per_s"] = t.steps_per_s();
  j[prefix + "rotor_steps_per_s"] = t.rotor_steps_per_s();
  j[prefix + "real_time_factor"] = t.real_time_factor();
  j[prefix + "status"] = t.status;
  j[prefix + "position_error_m"] = t.position_error_m;
}

int bench(const BenchOptions& o, const scenario::Scenario& scene, json head) {
  // ftasim and MuJoCo take turns, so that both see the same load on a shared machine.
  Best ours_best, mj_best;
  const auto ground = o.mujoco_ground == "box" ? bench::MujocoGround::Box : bench::MujocoGround::Plane;
  for (int i = 0; i < o.repeat; ++i) {
    engine::StageProfile profile;
    const bench::FlightTiming t = bench::time_ftasim(scene, &profile, o.thread_count);
    ours_best.offer(t, profile, 0.0);
    if (o.no_mujoco) continue;
    double physics_s = 0;
    const bench::FlightTiming m = bench::time_mujoco(scene, ground, &physics_s);
    mj_best.offer(m, {}, physics_s);
  }
  const bench::FlightTiming& ours = *ours_best.timing;
  const engine::StageProfile& profile = ours_best.profile;
  const std::optional<bench::FlightTiming>& mj = mj_best.timing;
  const double mj_physics_s = mj_best.physics_s;

  json j = std::move(head);
  j["bodies"] = ours.bodies;
  j["modules"] = ours.modules;
  j["rotors"] = ours.rotors;
  j["sim_s"] = ours.sim_s;
  j["steps"] = ours.steps;
  j["repeat"] = o.repeat;
  j["threads"] = o.thread_count;
  put_timing(j, "", ours);
  json stages = json::object();
  for (std::size_t i = 0; i < engine::kStageNames.size(); ++i) {
    const auto s = static_cast<engine::Stage>(i);
    if (profile.calls(s) == 0) continue;
    stages[std::string(engine::kStageNames[i])] = {{"calls", profile.calls(s)},
                                                   {"total_s", static_cast<double>(profile.total_ns(s)) * 1e-9},
                                                   {"threads", profile.threads(s)}};
  }
  j["stages"] = stages;
  if (mj) {
    put_timing(j, "mujoco_", *mj);
    j["mujoco_ground"] = o.mujoco_ground;
    j["mujoco_physics_s"] = mj_physics_s;
    j["speedup_over_mujoco"] = mj->wall_s / ours.wall_s;
  }
  const bool ok = ours.status == "ok" && (!mj || mj->status == "ok");

  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    fmt::print("ftasim bench {}: {} bod{}, {} modules, {} rotors, {} s simulated ({} steps at 1 kHz, control 500 Hz), "
               "{} thread{}, best of {}\n",
               j["scene"].get<std::string>(), ours.bodies, ours.bodies == 1 ? "y" : "ies", ours.modules, ours.rotors,
               ours.sim_s, ours.steps, o.thread_count, o.thread_count == 1 ? "" : "s", o.repeat);
    fmt::print("{:<22}{:>14}{:>14}\n", "", "ftasim", mj ? "mujoco" : "");
    const auto row = [&](const char* label, double a, std::optional<double> b, const char* format) {
      fmt::print("{:<22}{:>14}{:>14}\n", label, fmt::format(fmt::runtime(format), a),
                 b ? fmt::format(fmt::runtime(format), *b) : "");
    };
    const auto of_mj = [&](double (bench::FlightTiming::*f)() const) -> std::optional<double> {
      return mj ? std::optional<double>(((*mj).*f)()) : std::nullopt;
    };
    row("build_s", ours.build_s, mj ? std::optional<double>(mj->build_s) : std::nullopt, "{:.4f}");
    row("wall_s", ours.wall_s, mj ? std::optional<double>(mj->wall_s) : std::nullopt, "{:.4f}");
    row("steps_per_s", ours.steps_per_s(), of_mj(&bench::FlightTiming::steps_per_s), "{:.0f}");
    row("rotor_steps_per_s", ours.rotor_steps_per_s(), of_mj(&bench::FlightTiming::rotor_steps_per_s), "{:.3e}");
    row("real_time_factor", ours.real_time_factor(), of_mj(&bench::FlightTiming::real_time_factor), "{:.2f}");
    row("position_error_m", ours.position_error_m, mj ? std::optional<double>(mj->position_error_m) : std::nullopt,
        "{:.2e}");
    fmt::print("{:<22}{:>14}{:>14}\n", "status", ours.status, mj ? mj->status : "");
    if (mj) {
      fmt::print("{:<22}{:>14.4f}  (time inside mj_step; ground: {})\n", "mujoco_physics_s", mj_physics_s,
                 o.mujoco_ground);
      fmt::print("{:<22}{:>14.2f}  (mujoco wall_s / ftasim wall_s)\n", "speedup_over_mujoco", mj->wall_s / ours.wall_s);
    }
    fmt::print("ftasim stages:");
    for (auto it = stages.begin(); it != stages.end(); ++it)
      fmt::print(" {} {:.1f} %", it.key(), 100.0 * it.value()["total_s"].get<double>() / ours.wall_s);
    fmt::print("\n");
  }
  if (!ok) {
    std::cerr << "ftasim bench: the scene did not hold (status " << ours.status << (mj ? ", mujoco " + mj->status : "")
              << "): its timings do not describe a hover\n";
    return kExitFailure;
  }
  return kExitOk;
}

// The merge benchmark: no MuJoCo baseline (MuJoCo recompiles a model to change it, PITFALLS.md).
int bench_merge(const BenchOptions& o) {
  const auto rep = o.representation == "links" ? scenario::Representation::Links : scenario::Representation::Collapsed;
  const scenario::Scenario scene = bench::merge_scenario(o.level, rep, 16.0);
  std::vector<double> best;
  std::string status = "ok";
  int bodies_left = 0;
  for (int k = 0; k < o.repeat; ++k) {
    engine::Simulation sim(scene, o.thread_count);
    while (!sim.finished() && sim.merges() < 3) sim.step();
    status = std::string(engine::status_name(sim.status()));
    bodies_left = sim.body_count();
    const auto& walls = sim.merge_wall_s();
    if (best.empty()) best = walls;
    for (std::size_t i = 0; i < std::min(best.size(), walls.size()); ++i) best[i] = std::min(best[i], walls[i]);
  }
  const int modules = static_cast<int>(assembly::modules_in_level(o.level));
  json j = {{"scene", "merge"},   {"level", o.level},     {"representation", o.representation},
            {"modules", modules}, {"repeat", o.repeat},   {"merges", best.size()},
            {"merge_wall_s", best}, {"status", status}, {"bodies_left", bodies_left}};
  j["largest_merge_wall_s"] = best.empty() ? 0.0 : best.back();
  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    fmt::print("ftasim bench merge: four {}-module sub-assemblies of a level-{} assembly latching in turn ({}), best of {}\n",
               modules / 4, o.level, o.representation, o.repeat);
    for (std::size_t i = 0; i < best.size(); ++i)
      fmt::print("  merge {} ({} + {} modules): {:.3f} ms\n", i + 1, (i + 1) * modules / 4, modules / 4, 1e3 * best[i]);
  }
  if (best.size() != 3 || bodies_left != 1 || status != "ok") {
    std::cerr << "ftasim bench merge: the sub-assemblies did not all merge (" << best.size() << " merges, status " << status
              << ")\n";
    return kExitFailure;
  }
  return kExitOk;
}

// Saving and restoring a state: an n-assembly hovering for 0.2 s, its state saved and restored
// `repeat` times each (the fastest and the median of each). A restore recompiles the bodies'
// models and rebuilds Bullet's world; the restored run must then step as the saved one.
int bench_state(const BenchOptions& o) {
  const auto rep = o.representation == "links" ? scenario::Representation::Links : scenario::Representation::Collapsed;
  const scenario::Scenario scene = bench::hover_scenario(o.level, rep, 1.0);
  const engine::ScenarioSections sections = scenario::scenario_sections(scene);
  engine::Simulation sim(scene, o.thread_count);
  while (sim.time_s() < 0.2 - 1e-12) sim.step();
  std::vector<double> save_s, restore_s;
  std::string state;
  bool identical = true;
  for (int k = 0; k < o.repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    state = sim.save_state(sections);
    const auto t1 = std::chrono::steady_clock::now();
    engine::Simulation restored(scene, state, sections, o.thread_count);
    const auto t2 = std::chrono::steady_clock::now();
    save_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    restore_s.push_back(std::chrono::duration<double>(t2 - t1).count());
    identical = identical && restored.state_hash() == sim.state_hash();
    if (k == 0) {  // and the step after
      engine::Simulation copy(scene, state, sections, o.thread_count);
      engine::Simulation again(scene, state, sections, o.thread_count);
      copy.step();
      again.step();
      identical = identical && copy.state_hash() == again.state_hash();
    }
  }
  const auto best = [](std::vector<double> v) { return *std::min_element(v.begin(), v.end()); };
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const int modules = static_cast<int>(assembly::modules_in_level(o.level));
  json j = {{"scene", "state"},          {"level", o.level},          {"representation", o.representation},
            {"modules", modules},        {"repeat", o.repeat},        {"state_bytes", state.size()},
            {"save_s", best(save_s)},    {"save_median_s", median(save_s)},
            {"restore_s", best(restore_s)}, {"restore_median_s", median(restore_s)}, {"identical", identical}};
  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    fmt::print("ftasim bench state: a level-{} assembly ({} modules, {}) hovering, its state saved and restored, best of {}\n",
               o.level, modules, o.representation, o.repeat);
    fmt::print("  state {} bytes: save {:.3f} ms (median {:.3f}), restore {:.3f} ms (median {:.3f}){}\n", state.size(),
               1e3 * best(save_s), 1e3 * median(save_s), 1e3 * best(restore_s), 1e3 * median(restore_s),
               identical ? "" : "; the restored state DIFFERS");
  }
  if (!identical) {
    std::cerr << "ftasim bench state: the restored state is not the saved one\n";
    return kExitFailure;
  }
  return kExitOk;
}

// A benchmark's simulated time: finite, positive and at most an hour. CLI11's PositiveNumber lets
// NaN through and prints the whole of DBL_MAX when it refuses; this says the range in one line.
constexpr double kMaxBenchSeconds = 3600.0;
const CLI::Validator kBenchSeconds(
    [](std::string& text) -> std::string {
      double value = 0.0;
      if (CLI::detail::lexical_cast(text, value) && std::isfinite(value) && value > 0.0 && value <= kMaxBenchSeconds)
        return {};
      return fmt::format("expected a simulated time above 0 and at most {} s, got {}", kMaxBenchSeconds, text);
    },
    "SECONDS");

void add_thread_flag(CLI::App& verb, BenchOptions& o) {
  // Checked as text, by the rule `run --threads` uses.
  const CLI::Validator thread_rule(
      [](std::string& text) { return cli::parse_thread_count(text) ? std::string() : cli::thread_count_error(text); },
      "1..256");
  verb.add_option("--threads", o.thread_count, "threads of ftasim's parallel stages, 1 to 256 (default: all cores)")
      ->check(thread_rule);
}

void add_shared_flags(CLI::App& verb, BenchOptions& o) {
  verb.add_option("--seconds", o.seconds, "simulated time, above 0 and at most 3600 s (default 5)")->check(kBenchSeconds);
  verb.add_option("--repeat", o.repeat, "run each simulator this many times and report the fastest (default 1)")
      ->check(CLI::Range(1, 100));
  verb.add_flag("--json", o.json, "print one JSON object instead of a table");
  verb.add_option("--mujoco-ground", o.mujoco_ground,
                  "the baseline's ground: plane (MuJoCo's own, default) or box (ftasim's)")
      ->check(CLI::IsMember({"plane", "box"}));
  verb.add_flag("--no-mujoco", o.no_mujoco, "skip the MuJoCo baseline (ftasim figures only)");
  add_thread_flag(verb, o);
}

}  // namespace

void add_bench_commands(CLI::App& app, Action& action) {
  CLI::App* bench_cmd = app.add_subcommand("bench", "scene-level flight timings, ftasim against MuJoCo 2.2.2");
  bench_cmd->require_subcommand(1);
  bench::add_render_bench(*bench_cmd, action);
  bench::add_faults_bench(*bench_cmd, action);
  bench::add_loads_bench(*bench_cmd, action);

  auto hover = std::make_shared<BenchOptions>();
  CLI::App* h = bench_cmd->add_subcommand("hover", "one n-assembly hovering under its controller");
  h->add_option("--level", hover->level, "assembly level n (4^n modules)")
      ->required()
      ->check(CLI::Range(0, scenario::kMaxLevel));
  h->add_option("--representation", hover->representation, "links or collapsed (default collapsed)")
      ->check(CLI::IsMember({"links", "collapsed"}));
  add_shared_flags(*h, *hover);
  h->callback([&action, hover] {
    action = [hover] {
      const auto rep = hover->representation == "links" ? scenario::Representation::Links
                                                         : scenario::Representation::Collapsed;
      const json head = {{"scene", "hover"}, {"level", hover->level}, {"representation", hover->representation}};
      return bench(*hover, bench::hover_scenario(hover->level, rep, hover->seconds), head);
    };
  });

  auto merging = std::make_shared<BenchOptions>();
  CLI::App* mg = bench_cmd->add_subcommand(
      "merge", "the four sub-assemblies of an n-assembly latching in turn: the wall time of each merge");
  mg->add_option("--level", merging->level, "the assembly the merges build, n >= 1 (4^n modules)")
      ->required()
      ->check(CLI::Range(1, scenario::kMaxLevel));
  mg->add_option("--representation", merging->representation, "links or collapsed (default collapsed)")
      ->check(CLI::IsMember({"links", "collapsed"}));
  mg->add_option("--repeat", merging->repeat, "run it this many times and report the fastest of each merge (default 1)")
      ->check(CLI::Range(1, 100));
  mg->add_flag("--json", merging->json, "print one JSON object instead of a table");
  add_thread_flag(*mg, *merging);
  mg->callback([&action, merging] {
    action = [merging] { return bench_merge(*merging); };
  });

  auto saving = std::make_shared<BenchOptions>();
  CLI::App* st = bench_cmd->add_subcommand("state", "an n-assembly's whole state saved and restored: the wall time of each");
  st->add_option("--level", saving->level, "the hovering assembly, n >= 0 (4^n modules)")
      ->required()
      ->check(CLI::Range(0, scenario::kMaxLevel));
  st->add_option("--representation", saving->representation, "links or collapsed (default collapsed)")
      ->check(CLI::IsMember({"links", "collapsed"}));
  st->add_option("--repeat", saving->repeat, "save and restore this many times (default 1)")->check(CLI::Range(1, 100));
  st->add_flag("--json", saving->json, "print one JSON object instead of a table");
  add_thread_flag(*st, *saving);
  st->callback([&action, saving] {
    action = [saving] { return bench_state(*saving); };
  });

  auto fleet = std::make_shared<BenchOptions>();
  CLI::App* f =
      bench_cmd->add_subcommand("free", "N free Tetracopters hovering in one world, each under its own controller");
  f->add_option("--modules", fleet->modules, "number of Tetracopters, a power of 4 (1, 4, 16, ... 4096)")
      ->required()
      ->check(CLI::Range(1, 4096));
  add_shared_flags(*f, *fleet);
  f->callback([&action, fleet] {
    action = [fleet] {
      scenario::Scenario scene;
      try {
        scene = bench::free_scenario(fleet->modules, fleet->seconds);
      } catch (const std::invalid_argument& e) {  // not a power of 4: bad input, exit 2
        throw CLI::ValidationError("--modules", e.what());
      }
      return bench(*fleet, scene, json{{"scene", "free"}});
    };
  });
}

}  // namespace ftasim::cli
