// RotorBank: motor lag and per-body rotor wrench over structure-of-arrays.
#include "engine/rotor_bank.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ftasim::engine {

std::size_t RotorBank::add_body(std::span<const assembly::Rotor> rotors, const Eigen::Vector3d& com_m,
                                const assembly::RotorSpec& spec) {
  const std::size_t first = size();
  for (const auto& r : rotors) {
    const Eigen::Vector3d p = r.pos_m - com_m;
    pos_x_.push_back(p.x());
    pos_y_.push_back(p.y());
    pos_z_.push_back(p.z());
    axis_x_.push_back(r.axis.x());
    axis_y_.push_back(r.axis.y());
    axis_z_.push_back(r.axis.z());
    spin_.push_back(static_cast<double>(r.spin));
    thrust_coeff_.push_back(r.efficiency * spec.k_thrust_N_per_rad2s2);
    drag_coeff_.push_back(spec.k_drag_Nm_per_rad2s2);
    friction_coeff_.push_back(spec.k_friction_Nm_s_per_rad);
    inertia_.push_back(spec.inertia_kgm2);
    time_constant_.push_back(spec.motor_time_constant_s);
    w_min_.push_back(spec.speed_min_rad_s);
    w_max_.push_back(spec.speed_max_rad_s);
    lower_.push_back(spec.speed_min_rad_s);
    upper_.push_back(spec.speed_max_rad_s);
    speed_.push_back(0.0);
    command_.push_back(0.0);
    accel_.push_back(0.0);
    failed_.push_back(0);
    rotor_id_.push_back(r.id.value);
  }
  return first;
}

void RotorBank::set_failed(std::size_t i, bool failed) {
  failed_[i] = failed ? 1 : 0;
  lower_[i] = failed ? 0.0 : w_min_[i];
  upper_[i] = failed ? 0.0 : w_max_[i];
}

void RotorBank::update_motors(double dt_s) {
  double power_W = 0.0;
  for (std::size_t i = 0; i < speed_.size(); ++i) {
    const double target = std::clamp(command_[i], lower_[i], upper_[i]);
    const double before = speed_[i];
    // A zero time constant means an ideal motor that follows its command at once.
    const double keep = time_constant_[i] > 0.0 ? std::exp(-dt_s / time_constant_[i]) : 0.0;
    const double after = target + (before - target) * keep;
    speed_[i] = after;
    accel_[i] = (after - before) / dt_s;
    power_W += (drag_coeff_[i] * after * after + friction_coeff_[i] * after) * after;
  }
  shaft_energy_J_ += power_W * dt_s;
}

Wrench RotorBank::body_wrench(std::size_t begin, std::size_t end, const Eigen::Vector3d& omega_B) const {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    const double w = speed_[i];
    const Eigen::Vector3d a(axis_x_[i], axis_y_[i], axis_z_[i]);
    const Eigen::Vector3d r(pos_x_[i], pos_y_[i], pos_z_[i]);
    const Eigen::Vector3d thrust = thrust_coeff_[i] * w * w * a;
    force += thrust;
    // Reaction and friction oppose the spin; the spinning rotor's momentum s I_r w a turns with
    // the body (gyroscopic -omega x h) and its change is the spin-up torque -s I_r dw/dt a.
    const double s = spin_[i];
    const double axial = -s * (drag_coeff_[i] * w * w + friction_coeff_[i] * w + inertia_[i] * accel_[i]);
    torque += r.cross(thrust) + axial * a - omega_B.cross(s * inertia_[i] * w * a);
  }
  return Wrench{force, torque};
}

}  // namespace ftasim::engine
