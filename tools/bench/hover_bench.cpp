// Flight benchmark scenes and the timed ftasim run.
#include "tools/bench/hover_bench.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

#include "assembly/ids.h"
#include "assembly/module_geometry.h"
#include "engine/docking.h"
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

scenario::Scenario merge_scenario(int level, scenario::Representation representation, double seconds) {
  if (level < 1 || level > scenario::kMaxLevel)
    throw std::invalid_argument(fmt::format("a merge needs a level from 1 to {} (got {})", scenario::kMaxLevel, level));
  scenario::Scenario s = base_scene(seconds);
  s.name = fmt::format("bench-merge-{}", level);
  s.assembly.level = level;
  s.assembly.representation = representation;
  const double unit_m = assembly::module_geometry(s.module).submodule_circumradius_m;
  const std::int64_t quarter = assembly::modules_in_level(level - 1);
  for (int g = 0; g < 4; ++g) {
    scenario::InitialBody body;
    body.level = level - 1;
    body.first_module = static_cast<int>(g * quarter);
    // Sub-assembly 1 starts 2.5 cm out along its slot direction (inside the capture envelope,
    // outside contact: touching vertices would make Bullet push the bodies apart); 2 and 3 wait
    // 0.5 m out and fly in at 0.1 m/s in turn, so that each merge is one arrival.
    const Eigen::Vector3d slot = assembly::group_centre_lattice(level - 1, body.first_module, level).position(unit_m) +
                                 Eigen::Vector3d(0, 0, kHoverAltitude_m);
    const Eigen::Vector3d axis = (slot - Eigen::Vector3d(0, 0, kHoverAltitude_m)).normalized();
    const auto arr = [](const Eigen::Vector3d& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
    body.position_m = arr(g == 0 ? slot : slot + (g == 1 ? 0.025 : 0.5) * axis);
    // Each script aims at the slot (a body's own controller would otherwise hold it against the
    // capture's bounded pull: 2 N is little for a 200 kg 4-assembly).
    if (g == 1) {
      body.path = scenario::Path::Linear;
      body.waypoints = {scenario::Waypoint{0.5, arr(slot), 0.0, {}}};
    } else if (g >= 2) {
      const double start_s = 1.0 + 6.0 * (g - 2);
      body.path = scenario::Path::Linear;
      body.waypoints = {scenario::Waypoint{start_s, body.position_m, 0.0, {}},
                        scenario::Waypoint{start_s + 5.0, arr(slot), 0.0, {}}};
    }
    s.initial.push_back(body);
  }
  return s;
}

FlightTiming time_ftasim(const scenario::Scenario& scene, engine::StageProfile* profile, int threads) {
  using Clock = std::chrono::steady_clock;
  const auto built = Clock::now();
  engine::Simulation sim(scene, threads);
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
  t.status = std::string(engine::status_name(sim.status()));
  t.position_error_m = sim.position_error_m();
  if (profile) *profile = sim.profile();
  return t;
}

}  // namespace ftasim::bench
