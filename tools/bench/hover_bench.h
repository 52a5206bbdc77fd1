// Flight benchmark scenes built in code (a hovering assembly, N free Tetracopters) and ftasim's timing loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/scenario.h"
#include "engine/stage_profile.h"

namespace ftasim::bench {

// Height of every body's geometric centre: a level-6 assembly's lowest vertex is still 3.6 m up.
inline constexpr double kHoverAltitude_m = 10.0;
// Between neighbouring free Tetracopters (circumradius 0.30 m): no two colliders' boxes touch.
inline constexpr double kFreeSpacing_m = 1.5;

// One n-assembly holding its starting point, at 1 kHz physics and 500 Hz control.
scenario::Scenario hover_scenario(int level, scenario::Representation representation, double seconds);

// `modules` free Tetracopters on a square grid at the hover altitude, each its own body under its
// own controller; `modules` must be a power of 4 (the Spec's assembly level covers exactly
// 4^level modules, all of them in some initial body). Throws std::invalid_argument otherwise.
scenario::Scenario free_scenario(int modules, double seconds);

// The four (level-1)-sub-assemblies of a level-`level` target (level >= 1), each one body at the
// hover altitude, sub-assembly 0 in its slot, 1 captured at once from 2.5 cm out, 2 and 3 flying
// in from 0.5 m at 0.1 m/s in turn: they latch and merge one after another (the last merge builds the whole
// level-`level` assembly from three quarters and one quarter of it). For timing merges.
scenario::Scenario merge_scenario(int level, scenario::Representation representation, double seconds);

// One timed run. Wall time covers the stepping only; building the model is build_s.
struct FlightTiming {
  int bodies = 0;
  int modules = 0;
  std::size_t rotors = 0;
  std::int64_t steps = 0;
  double sim_s = 0;    // simulated time
  double build_s = 0;  // compiling the scene into the simulator's model
  double wall_s = 0;   // stepping only
  std::string status;  // "ok" or why the run stopped early
  double position_error_m = 0;  // largest distance of a body from its setpoint at the end

  double steps_per_s() const { return static_cast<double>(steps) / wall_s; }
  double rotor_steps_per_s() const { return static_cast<double>(rotors) * steps_per_s(); }
  double real_time_factor() const { return sim_s / wall_s; }
};

// Flies the scene in ftasim (engine::Simulation, single thread) for its whole duration; the
// engine's per-stage profile of the run is copied to `profile` when given.
FlightTiming time_ftasim(const scenario::Scenario& scene, engine::StageProfile* profile = nullptr, int threads = 1);

}  // namespace ftasim::bench
