// RotorBank: every rotor of a simulation as structure-of-arrays, with the motor lag and the per-body rotor wrench.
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

// Rotors ordered by body, each body's rotors contiguous; `rotor_id` maps back to the flat id.
// Plain arrays so that the per-step loops vectorise and touch memory once.
class RotorBank {
 public:
  RotorBank() = default;
  // Rotors of one body, positions relative to the body's centre of mass (frame B); returns the
  // index of the body's first rotor. Call once per body, bodies in order.
  std::size_t add_body(std::span<const assembly::Rotor> rotors, const Eigen::Vector3d& com_m,
                       const assembly::RotorSpec& spec);

  std::size_t size() const { return speed_.size(); }

  // Commands, clamped to the rotor's bounds [w_min, w_max] ([0, 0] when failed) as they are set
  // (and again when the bounds change), are reached through a first-order lag, integrated exactly
  // over dt: w <- c + (w - c) exp(-dt / tau). Records dw/dt for the spin-up
  // torque and adds the step's shaft energy (aerodynamic and friction) to `shaft_energy_J`.
  void update_motors(double dt_s);

  // The wrench of rotors [begin, end) on a body turning at omega_B: thrust, reaction and friction
  // torque, gyroscopic torque of the spinning rotors and their spin-up torque (PHYSICS.md 1a, 2).
  Wrench body_wrench(std::size_t begin, std::size_t end, const Eigen::Vector3d& omega_B) const;

  // update_motors for rotors [begin, end) only, then their body_wrench at the new speeds, in one
  // pass over the arrays (the step's hot loop: each rotor's data is read once). Call it once per
  // step for every range of a partition of the bank, instead of update_motors.
  Wrench advance(std::size_t begin, std::size_t end, double dt_s, const Eigen::Vector3d& omega_B);
  // advance's work on [begin, end) without the total and without adding to shaft_energy_J():
  // disjoint ranges may run at once on different threads, once prepare(dt_s) has run. advance
  // is exactly advance_sums, total and add_shaft_energy(energy_J) in turn.
  RotorSums advance_sums(std::size_t begin, std::size_t end, double dt_s);
  void prepare(double dt_s) { prepare_lag(dt_s); }
  void add_shaft_energy(double energy_J) { shaft_energy_J_ += energy_J; }

  // The bearing-friction torque sum -s k_F w a of rotors [begin, end): linear in w, so the
  // allocation (in w^2) leaves it out and the controller adds it back as a feedforward.
  Eigen::Vector3d friction_torque_B(std::size_t begin, std::size_t end) const;

  void set_command(std::size_t i, double w_rad_s) { command_[i] = std::clamp(w_rad_s, lower_[i], upper_[i]); }
  std::span<const double> command_rad_s() const { return command_; }
  std::span<const double> speed_rad_s() const { return speed_; }
  // w^2 of every rotor, kept with the speeds (the allocator's preferred point).
  std::span<const double> speed_squared_rad2_s2() const { return speed_sq_; }
  // Sets a rotor's speed directly (initial conditions; no acceleration is recorded).
  void set_speed(std::size_t i, double w_rad_s);
  // Every rotor at its command at once, as a flight that starts from hover (no spin-up torque).
  void hold_commands();
  std::span<const std::int32_t> rotor_id() const { return rotor_id_; }
  std::span<const double> lower_rad_s() const { return lower_; }
  std::span<const double> upper_rad_s() const { return upper_; }
  std::span<const std::uint8_t> failed() const { return failed_; }
  void set_failed(std::size_t i, bool failed);
  // The rotor of a crashed body: disarmed for good (bounds [0, 0], command 0, spinning down through
  // the motor lag), not a fault: failed() stays as it was.
  void stop(std::size_t i);
  std::span<const std::uint8_t> stopped() const { return stopped_; }
  // After a merge rebuilt the bank (bodies in a new order): every rotor takes over the speed,
  // command, acceleration, failure and stop of the rotor with the same flat id in `old`, and the
  // shaft energy so far carries over. Rotors not in `old` keep what they have.
  void take_state(const RotorBank& old);
  double max_speed_rad_s(std::size_t i) const { return w_max_[i]; }
  // Changes whenever a rotor's bounds change, so that users can cache what depends on them.
  std::uint64_t bounds_version() const { return bounds_version_; }
  double shaft_energy_J() const { return shaft_energy_J_; }
  // Everything that changes while stepping (the constants are the Model's).
  // Whether every state array has one entry per rotor (a state read back must).
  bool state_fits() const {
    const std::size_t n = size();
    for (const auto* a : {&speed_sq_, &command_, &accel_, &lower_, &upper_})
      if (a->size() != n) return false;
    return rotor_id_.size() == n && failed_.size() == n && stopped_.size() == n && pos_x_.size() == n;
  }
  template <class V>
  void visit_state(V& v) {
    // The rotors' flat ids are the model's (the layout): written as a vector, checked on reading.
    v.fixed(rotor_id_.size());
    for (const std::int32_t id : rotor_id_) v.fixed(static_cast<std::uint64_t>(static_cast<std::int64_t>(id)));
    v(speed_);
    v(speed_sq_);
    v(command_);
    v(accel_);
    v(lower_);
    v(upper_);
    v(failed_);
    v(stopped_);
    v(shaft_energy_J_);
  }

 private:
  struct Kernel;  // the per-rotor wrench terms shared by advance() and body_wrench()
  // Geometry, body frame relative to the body's com.
  std::vector<double> pos_x_, pos_y_, pos_z_, axis_x_, axis_y_, axis_z_, arm_x_, arm_y_, arm_z_;
  // Constants per rotor.
  std::vector<double> spin_, thrust_coeff_, drag_coeff_, friction_coeff_, inertia_, time_constant_, w_min_, w_max_;
  // The same constants with the spin sign folded in (s k_D, s k_F, s I_r): fewer arrays in the hot loop.
  std::vector<double> spin_drag_, spin_friction_, spin_inertia_;
  // State.
  std::vector<double> speed_, speed_sq_, command_, accel_, lower_, upper_;
  std::vector<double> keep_;  // exp(-dt / tau) for keep_dt_s_
  double keep_dt_s_ = -1.0;
  void prepare_lag(double dt_s);
  std::vector<std::uint8_t> failed_, stopped_;
  std::vector<std::int32_t> rotor_id_;
  double shaft_energy_J_ = 0.0;
  std::uint64_t bounds_version_ = 0;
};

}  // namespace ftasim::engine
