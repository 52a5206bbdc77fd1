// RotorBank: the constants of every rotor of a simulation as structure-of-arrays, with the motor lag and the per-body rotor wrench over a RotorState.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "assembly/module_spec.h"
#include "engine/partial_sums.h"
#include "assembly/rotor_set.h"
#include "engine/body_state.h"
#include "engine/rotor_state.h"

namespace ftasim::engine {

// The lane sums of a rotor range's wrench and shaft power (partial_sums.h), before they are added
// up: ranges of one body computed apart (in parallel) are combined lane by lane in a fixed order.
struct RotorSums {
  Lanes fx{}, fy{}, fz{}, tx{}, ty{}, tz{}, hx{}, hy{}, hz{}, power_W{};
  void add(const RotorSums& o);
  // The wrench on a body turning at omega_B (the gyroscopic terms need it once, for the sum).
  Wrench total(const Eigen::Vector3d& omega_B) const;
  double energy_J(double dt_s) const { return lanes_total(power_W) * dt_s; }
};

// A rotor as it truly is where it differs from the model the controller and allocator use (the
// scenario's `uncertainty`): its thrust constant, reaction torque constant and motor time
// constant times these.
struct RotorTruth {
  double thrust_factor = 1.0, torque_factor = 1.0, time_constant_factor = 1.0;
};

// The rotors' constants (the Model's): every rotor of a simulation ordered by body, each body's
// rotors contiguous, as structure-of-arrays so that the per-step loops vectorise and touch memory
// once; `rotor_id` maps back to the flat id. What changes is a RotorState in the same order
// (initial_state), which every stepping call takes.
class RotorBank {
 public:
  RotorBank() = default;
  // Rotors of one body, positions relative to the body's centre of mass (frame B); returns the
  // index of the body's first rotor. Call once per body, bodies in order. `truth`: each rotor's
  // (in `rotors`' order), or empty for the nominal rotors.
  std::size_t add_body(std::span<const assembly::Rotor> rotors, const Eigen::Vector3d& com_m,
                       const assembly::RotorSpec& spec, std::span<const RotorTruth> truth = {});

  std::size_t size() const { return rotor_id_.size(); }
  // Every rotor at rest, within its speed range, not failed.
  RotorState initial_state() const;

  // Commands (kept within the rotor's bounds, RotorState) are reached through a first-order lag,
  // integrated exactly over dt: w <- c + (w - c) exp(-dt / tau). Records dw/dt for the spin-up
  // torque and adds the step's shaft energy (aerodynamic and friction) to `shaft_energy_J`.
  void update_motors(RotorState& s, double dt_s);

  // The wrench of rotors [begin, end) on a body turning at omega_B: thrust, reaction and friction
  // torque, gyroscopic torque of the spinning rotors and their spin-up torque (PHYSICS.md 1a, 2).
  Wrench body_wrench(const RotorState& s, std::size_t begin, std::size_t end, const Eigen::Vector3d& omega_B) const;

  // update_motors for rotors [begin, end) only, then their body_wrench at the new speeds, in one
  // pass over the arrays (the step's hot loop: each rotor's data is read once). Call it once per
  // step for every range of a partition of the bank, instead of update_motors.
  Wrench advance(RotorState& s, std::size_t begin, std::size_t end, double dt_s, const Eigen::Vector3d& omega_B);
  // advance's work on [begin, end) without the total and without adding to shaft_energy_J:
  // disjoint ranges may run at once on different threads, once prepare(dt_s) has run. advance
  // is exactly advance_sums, total and add_shaft_energy(energy_J) in turn.
  RotorSums advance_sums(RotorState& s, std::size_t begin, std::size_t end, double dt_s) const;
  void prepare(double dt_s) { prepare_lag(dt_s); }

  // Rotor i's own share of body_wrench, for loads placed where the rotor sits: its thrust (along
  // its axis, at its hub) and its couple (reaction, friction, spin-up and gyroscopic torques),
  // body frame. Summed with the thrusts' moments they are body_wrench's wrench, to rounding.
  void rotor_load(const RotorState& s, std::size_t i, const Eigen::Vector3d& omega_B, Eigen::Vector3d& force_B,
                  Eigen::Vector3d& couple_B) const;

  // The bearing-friction torque sum -s k_F w a of rotors [begin, end): linear in w, so the
  // allocation (in w^2) leaves it out and the controller adds it back as a feedforward.
  Eigen::Vector3d friction_torque_B(const RotorState& s, std::size_t begin, std::size_t end) const;

  std::span<const std::int32_t> rotor_id() const { return rotor_id_; }
  double max_speed_rad_s(std::size_t i) const { return w_max_[i]; }
  double min_speed_rad_s(std::size_t i) const { return w_min_[i]; }
  // A fault as the rotor has it (the motor model obeys it from the next advance): off, bounds
  // [0, 0] (it spins down through the lag); stuck, bounds [speed, speed] (`speed_rad_s` NaN: the
  // speed it has); degraded, thrust and reaction torque times `factor`. The command is clamped
  // into the new bounds; a stopped rotor (a crashed body's) stays at [0, 0]. The allocator knows
  // nothing of it until detect_fault.
  void apply_fault(RotorState& s, std::size_t i, RotorFault mode, double speed_rad_s, double factor) const;
  // The controller learns of rotor i's fault: the allocator bounds it from then on to what it can
  // still do (control_body).
  void detect_fault(RotorState& s, std::size_t i) const;
  // An off fault known at once (true), or a healthy rotor again (false).
  void set_failed(RotorState& s, std::size_t i, bool failed) const;
  // After a merge rebuilt the bank (bodies in a new order): the state in which every rotor takes
  // over the speed, command, acceleration, failure and stop of the rotor with the same flat id
  // in `old_state` (of `old`), and the shaft energy so far carries over. Rotors not in `old`
  // start as in initial_state.
  RotorState take_state(const RotorBank& old, const RotorState& old_state) const;

 private:
  struct Kernel;  // the per-rotor wrench terms shared by advance() and body_wrench()
  // Geometry, body frame relative to the body's com.
  std::vector<double> pos_x_, pos_y_, pos_z_, axis_x_, axis_y_, axis_z_, arm_x_, arm_y_, arm_z_;
  // Constants per rotor.
  std::vector<double> spin_, thrust_coeff_, drag_coeff_, friction_coeff_, inertia_, time_constant_, w_min_, w_max_;
  // The same constants with the spin sign folded in (s k_D, s k_F, s I_r): fewer arrays in the hot loop.
  std::vector<double> spin_drag_, spin_friction_, spin_inertia_;
  std::vector<double> keep_;  // exp(-dt / tau) for keep_dt_s_
  double keep_dt_s_ = -1.0;
  void prepare_lag(double dt_s);
  std::vector<std::int32_t> rotor_id_;
};

}  // namespace ftasim::engine
