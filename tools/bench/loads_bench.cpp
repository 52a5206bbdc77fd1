// The latch loads timed: a hovering n-assembly flown with outputs.latch_loads, each record step's LatchLoads::compute timed (the first, which sets the body's truss up and factors it, apart).
#include "tools/bench/loads_bench.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/latch_loads.h"
#include "engine/simulation.h"
#include "tools/bench/hover_bench.h"

namespace ftasim::bench {

namespace {

using nlohmann::json;

struct LoadsBenchFlags {
  int level = 5;
  double seconds = 1.0;
  bool json = false;
};

int run_loads_bench(const LoadsBenchFlags& o) {
  scenario::Scenario scene = hover_scenario(o.level, scenario::Representation::Collapsed, o.seconds);
  scene.outputs.latch_loads = true;
  engine::Simulation sim(scene, 1);
  engine::LatchLoads loads(sim.scenario());
  std::vector<double> solve_s;
  double setup_s = 0.0;
  std::size_t rows = 0;
  while (!sim.finished()) {
    sim.step();
    if (!sim.record_due()) continue;
    const auto t0 = std::chrono::steady_clock::now();
    loads.compute(sim);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (loads.solves() == 1 && setup_s == 0.0) setup_s = wall;  // the first: set-up, factor and solve
    else solve_s.push_back(wall);
    rows = loads.rows().size();
  }
  if (solve_s.empty()) {
    std::cerr << "ftasim bench loads: no record step after the first (fly longer: --seconds)\n";
    return cli::kExitFailure;
  }
  std::sort(solve_s.begin(), solve_s.end());
  const double median = solve_s[solve_s.size() / 2];
  const json j = {{"scene", "loads"},
                  {"level", o.level},
                  {"modules", sim.module_count()},
                  {"ports", rows},
                  {"records", solve_s.size() + 1},
                  {"setup_and_first_solve_s", setup_s},
                  {"solve_best_s", solve_s.front()},
                  {"solve_median_s", median},
                  {"solve_worst_s", solve_s.back()},
                  {"target_s", 0.020},
                  {"max_residual_N", loads.max_residual_N()},
                  {"status", std::string(engine::status_name(sim.status()))}};
  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    fmt::print("ftasim bench loads: a hovering level-{} assembly ({} modules, {} latches), {} records, one core\n", o.level,
               sim.module_count(), rows, solve_s.size() + 1);
    fmt::print("  set-up (truss, factor) and first solve {:9.2f} ms\n", 1e3 * setup_s);
    fmt::print("  solve per record: best {:.2f} ms, median {:.2f} ms, worst {:.2f} ms (target 20 ms)\n", 1e3 * solve_s.front(),
               1e3 * median, 1e3 * solve_s.back());
    fmt::print("  largest residual {:.3e} N\n", loads.max_residual_N());
  }
  return sim.status() == engine::RunStatus::Ok ? cli::kExitOk : cli::kExitFailure;
}

}  // namespace

void add_loads_bench(CLI::App& bench, cli::Action& action) {
  auto o = std::make_shared<LoadsBenchFlags>();
  CLI::App* f = bench.add_subcommand("loads", "the latch-load solve per record step of a hovering n-assembly (outputs.latch_loads)");
  f->add_option("--level", o->level, "the assembly's level, 1 to 5 (default 5)")->check(CLI::Range(1, 5));
  f->add_option("--seconds", o->seconds, "simulated time, records at the scenario's 50 Hz (default 1)")->check(CLI::Range(0.05, 60.0));
  f->add_flag("--json", o->json, "print one JSON object instead of a table");
  f->callback([&action, o] { action = [o] { return run_loads_bench(*o); }; });
}

}  // namespace ftasim::bench
