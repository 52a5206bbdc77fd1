// RotorState: what changes of every rotor while stepping, in the rotor bank's order (the bank holds the constants).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace ftasim::engine {

// A rotor's fault (RotorState::fault and ::known): the values are those of scenario::FaultMode
// plus one, 0 being none.
enum RotorFault : std::uint8_t { kNoFault = 0, kFaultOff = 1, kFaultStuck = 2, kFaultDegraded = 3 };

// Speeds, commands and bounds are rad/s; a rotor's bounds are its speed range, [0, 0] when off
// or stopped. Commands stay within the bounds (set_command clamps; RotorBank re-clamps when the
// bounds change).
struct RotorState {
  std::vector<double> speed_rad_s, speed_sq_rad2_s2, command_rad_s, accel_rad_s2, lower_rad_s, upper_rad_s;
  std::vector<std::uint8_t> stopped;  // 1: stopped (a crashed body's rotor, not a fault)
  // A fault as the rotor has it (RotorFault) and as the controller knows it (detection may come
  // later, or never): the motor model obeys `fault` at once, the allocator only `known`.
  std::vector<std::uint8_t> fault, known;
  std::vector<double> thrust_factor;      // thrust and reaction torque multiplier (degraded: < 1)
  std::vector<double> known_speed_rad_s;  // known stuck: the speed the allocator holds it at
  std::vector<double> known_factor;       // known degraded: the factor the allocator counts with
  double shaft_energy_J = 0.0;                // aerodynamic and friction shaft energy so far
  // Changes whenever a rotor's bounds change, so that users can cache what depends on them: a
  // cache key, not state (not in the field list; a restored state starts it again, and the
  // caches are rebuilt).
  std::uint64_t bounds_version = 0;

  std::size_t size() const { return speed_rad_s.size(); }
  // Whether every array has n entries (a state read back must fit its model).
  bool fits(std::size_t n) const {
    for (const auto* a : {&speed_rad_s, &speed_sq_rad2_s2, &command_rad_s, &accel_rad_s2, &lower_rad_s, &upper_rad_s})
      if (a->size() != n) return false;
    for (const auto* a : {&thrust_factor, &known_speed_rad_s, &known_factor})
      if (a->size() != n) return false;
    return stopped.size() == n && fault.size() == n && known.size() == n;
  }

  void set_command(std::size_t i, double w_rad_s) { command_rad_s[i] = std::clamp(w_rad_s, lower_rad_s[i], upper_rad_s[i]); }
  // Sets a rotor's speed directly (initial conditions; no acceleration is recorded).
  void set_speed(std::size_t i, double w_rad_s) {
    speed_rad_s[i] = w_rad_s;
    speed_sq_rad2_s2[i] = w_rad_s * w_rad_s;
    accel_rad_s2[i] = 0.0;
  }
  // Every rotor at its command at once, as a flight that starts from hover (no spin-up torque).
  void hold_commands() {
    for (std::size_t i = 0; i < size(); ++i) set_speed(i, command_rad_s[i]);
  }
  // The rotor of a crashed body: disarmed for good (bounds [0, 0], command 0, spinning down
  // through the motor lag), not a fault: `fault` stays as it was.
  void stop(std::size_t i) {
    ++bounds_version;
    stopped[i] = 1;
    lower_rad_s[i] = upper_rad_s[i] = command_rad_s[i] = 0.0;
  }
  void add_shaft_energy(double energy_J) { shaft_energy_J += energy_J; }
  // Whether rotor i has a fault of any mode (detected or not).
  bool has_fault(std::size_t i) const { return fault[i] != kNoFault; }
  // Rotor i takes over everything of rotor j of `o` (a merge's new rotor order): every per-rotor
  // array above, listed once here.
  void take_rotor(std::size_t i, const RotorState& o, std::size_t j) {
    for (auto [to, from] : {std::pair{&speed_rad_s, &o.speed_rad_s}, std::pair{&speed_sq_rad2_s2, &o.speed_sq_rad2_s2},
                            std::pair{&command_rad_s, &o.command_rad_s}, std::pair{&accel_rad_s2, &o.accel_rad_s2},
                            std::pair{&lower_rad_s, &o.lower_rad_s}, std::pair{&upper_rad_s, &o.upper_rad_s},
                            std::pair{&thrust_factor, &o.thrust_factor}, std::pair{&known_speed_rad_s, &o.known_speed_rad_s},
                            std::pair{&known_factor, &o.known_factor}})
      (*to)[i] = (*from)[j];
    for (auto [to, from] : {std::pair{&stopped, &o.stopped}, std::pair{&fault, &o.fault}, std::pair{&known, &o.known}})
      (*to)[i] = (*from)[j];
  }
};

template <class V>
void visit_fields(V& v, RotorState& s) {
  v(s.speed_rad_s);
  v(s.speed_sq_rad2_s2);
  v(s.command_rad_s);
  v(s.accel_rad_s2);
  v(s.lower_rad_s);
  v(s.upper_rad_s);
  v(s.stopped);
  v(s.fault);
  v(s.known);
  v(s.thrust_factor);
  v(s.known_speed_rad_s);
  v(s.known_factor);
  v(s.shaft_energy_J);
}

}  // namespace ftasim::engine
