// Scenarios the engine tests build in code (one whole n-assembly at rest, rotors off), and picking events of one type.
#pragma once

#include <variant>
#include <vector>

#include "engine/events.h"
#include "engine/scenario.h"

namespace ftasim::engine::testing {

// The events of type T among `events`, in order.
template <class T>
std::vector<T> of_type(const std::vector<Event>& events) {
  std::vector<T> out;
  for (const Event& e : events)
    if (const T* x = std::get_if<T>(&e)) out.push_back(*x);
  return out;
}

// A level-`level` target flown as one assembled body at the origin, every other key its default.
inline scenario::Scenario scenario_of_level(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody b;
  b.level = level;
  s.initial = {b};
  return s;
}

// Every rotor of the target assembly commanded 0 from t = 0: an open-loop table, as a
// `sim.rotor_commands` file with one row of zeros would give.
inline void rotors_off(scenario::Scenario& s) {
  const std::size_t rotors = 4u << (2 * s.assembly.level);
  s.sim.rotor_commands.file = "off.csv";
  s.sim.rotor_commands.rotors = rotors;
  s.sim.rotor_commands.t_s = {0.0};
  s.sim.rotor_commands.speed_rad_s.assign(rotors, 0.0);
}

}  // namespace ftasim::engine::testing
