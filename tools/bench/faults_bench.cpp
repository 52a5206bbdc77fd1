// The fault analysis timed task by task, best of --repeat, each with the answer it gave (so that a faster wrong answer shows).
#include "tools/bench/faults_bench.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "assembly/control_margin.h"
#include "assembly/fatal_failures.h"
#include "assembly/hover_feasibility.h"

namespace ftasim::bench {

namespace {

using nlohmann::json;

struct FaultsBenchFlags {
  int max_level = 5;
  int repeat = 1;
  bool json = false;
};

struct Task {
  std::string name;
  int level;
  double target_s;  // the bound on one core (0: none stated)
  std::function<json(const assembly::HoverProblem&)> run;
};

int run_faults_bench(const FaultsBenchFlags& o) {
  const auto facet_pass = [](const assembly::HoverProblem& p) {
    const auto s = assembly::min_fatal_failures(p);
    return json{{"min_fatal", s.upper_bound}, {"proven", s.proven}};
  };
  const std::vector<Task> tasks = {
      {"min_fatal_exhaustive", 1, 1.0,
       [](const assembly::HoverProblem& p) {
         const auto s = assembly::exhaustive_min_fatal(p, assembly::hover_symmetries(p), 16);
         return json{{"min_fatal", s.upper_bound}, {"proven", s.proven}};
       }},
      {"min_fatal_facets", 2, 60.0, facet_pass},
      {"min_fatal_facets", 3, 60.0, facet_pass},
      {"control_margin_exact", 3, 10.0,
       [](const assembly::HoverProblem& p) { return json{{"control_margin", assembly::control_margin(p, {})}}; }},
      {"feasibility_and_reserves", 5, 1.0,
       [](const assembly::HoverProblem& p) {
         const auto h = assembly::hover_feasibility(p, {});
         const auto r = assembly::hover_reserves(p, {}, h);
         return json{{"feasible", h.feasible}, {"yaw_reserve_Nm", r.yaw_Nm}};
       }},
      {"control_margin_bounds", 5, 0.0,
       [](const assembly::HoverProblem& p) {
         const auto b = assembly::control_margin_bounds(p, {});
         return json{{"lower", b.lower}, {"upper", b.upper}};
       }},
      {"min_fatal_bounds", 4, 0.0,
       [](const assembly::HoverProblem& p) {
         const auto s = assembly::min_fatal_failures(p);
         return json{{"lower_bound", s.lower_bound}, {"upper_bound", s.upper_bound}};
       }},
  };
  json rows = json::array();
  if (!o.json)
    fmt::print("ftasim bench faults: the static fault analysis of the default module, one core, best of {}\n", o.repeat);
  for (const Task& t : tasks) {
    if (t.level > o.max_level) continue;
    const assembly::HoverProblem p = assembly::fault_analysis_problem(assembly::ModuleSpec{}, t.level);
    double best = 1e300;
    json answer;
    for (int k = 0; k < o.repeat; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      answer = t.run(p);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    json row = {{"task", t.name}, {"level", t.level}, {"rotors", p.rotor_count()}, {"wall_s", best}, {"answer", answer}};
    row["target_s"] = t.target_s > 0 ? json(t.target_s) : json(nullptr);
    if (!o.json)
      fmt::print("  {:<26} level {} ({:>4} rotors) {:>9.3f} s{}  {}\n", t.name, t.level, p.rotor_count(), best,
                 t.target_s > 0 ? fmt::format(" (target {:g} s)", t.target_s) : std::string(14, ' '), answer.dump());
    rows.push_back(row);
  }
  if (o.json) std::cout << json{{"scene", "faults"}, {"repeat", o.repeat}, {"tasks", rows}}.dump(2) << '\n';
  return cli::kExitOk;
}

}  // namespace

void add_faults_bench(CLI::App& bench, cli::Action& action) {
  auto o = std::make_shared<FaultsBenchFlags>();
  CLI::App* f = bench.add_subcommand("faults", "the static fault analysis task by task: minimum fatal sets, margins, reserves");
  f->add_option("--max-level", o->max_level, "skip the tasks above this level, 1 to 5 (default 5)")->check(CLI::Range(1, 5));
  f->add_option("--repeat", o->repeat, "run each task this many times and report the fastest (default 1)")
      ->check(CLI::Range(1, 100));
  f->add_flag("--json", o->json, "print one JSON object instead of a table");
  f->callback([&action, o] { action = [o] { return run_faults_bench(*o); }; });
}

}  // namespace ftasim::bench
