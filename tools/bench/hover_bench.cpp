// Flight benchmark scenes and the timed ftasim run.
#include "tools/bench/hover_bench.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

#include "assembly/ids.h"
#include "engine/simulation.h"

namespace ftasim::bench {

namespace {
// What every flight benchmark shares: the rates of the issue, the full rotor model and controller.
scenario::Scenario base_scene(double seconds) {
  if (!(seconds > 0.0)) throw std::invalid_argument(fmt::format("the simulated time must be positive (got {} s)", seconds));
  scenario::Scenario s;
  s.sim.duration_s = seconds;
  s.sim.physics_rate_hz = 1000.0;
  s.sim.control_rate_hz = 500.0;
  s.sim.record_rate_hz = 50.0;  // nothing is recorded; the rate only has to divide the physics rate
  s.controller.type = scenario::ControllerType::Pid;
  return s;
}
}  // namespace

scenario::Scenario hover_scenario(int level, scenario::Representation representation, double seconds) {
  if (level < 0 || level > scenario::kMaxLevel)
    throw std::invalid_argument(fmt::format("the assembly level must be 0..{} (got {})", scenario::kMaxLevel, level));
  scenario::Scenario s = base_scene(seconds);
  s.name = fmt::format("bench-hover-level{}", level);
  s.assembly.level = level;
  s.assembly.representation = representation;
  scenario::InitialBody body;
  body.level = level;
  body.position_m = {0.0, 0.0, kHoverAltitude_m};
  s.initial = {body};
  return s;
}

scenario::Scenario free_scenario(int modules, double seconds) {
  int level = 0;
  while (level < scenario::kMaxLevel && assembly::modules_in_level(level) < modules) ++level;
  if (modules < 1 || assembly::modules_in_level(level) != modules)
    throw std::invalid_argument(fmt::format("the number of modules must be a power of 4 from 1 to {} (got {})",
                                            assembly::modules_in_level(scenario::kMaxLevel), modules));
  scenario::Scenario s = base_scene(seconds);
  s.name = fmt::format("bench-free-{}", modules);
  s.assembly.level = level;  // the target assembly: its latch hardware is on every module
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(modules))));
  const double half = 0.5 * kFreeSpacing_m * (side - 1);
  for (int i = 0; i < modules; ++i) {
    scenario::InitialBody body;
    body.level = 0;
    body.first_module = i;
    body.position_m = {kFreeSpacing_m * (i % side) - half, kFreeSpacing_m * (i / side) - half, kHoverAltitude_m};
    s.initial.push_back(body);
  }
  return s;
}

FlightTiming time_ftasim(const scenario::Scenario& scene, engine::StageProfile* profile) {
  using Clock = std::chrono::steady_clock;
  const auto built = Clock::now();
  engine::Simulation sim(scene);
  const auto start = Clock::now();
  while (!sim.finished()) sim.step();
  const auto end = Clock::now();
  FlightTiming t;
  t.bodies = sim.body_count();
  t.modules = sim.module_count();
  t.rotors = sim.rotors().size();
  t.steps = sim.steps();
  t.sim_s = sim.time_s();
  t.build_s = std::chrono::duration<double>(start - built).count();
  t.wall_s = std::chrono::duration<double>(end - start).count();
  t.status = sim.status();
  t.position_error_m = sim.position_error_m();
  if (profile) *profile = sim.profile();
  return t;
}

}  // namespace ftasim::bench
