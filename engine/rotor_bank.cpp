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
    const Eigen::Vector3d arm = p.cross(r.axis);  // moment of a unit thrust about the com
    arm_x_.push_back(arm.x());
    arm_y_.push_back(arm.y());
    arm_z_.push_back(arm.z());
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
  ++bounds_version_;
  failed_[i] = failed ? 1 : 0;
  lower_[i] = failed ? 0.0 : w_min_[i];
  upper_[i] = failed ? 0.0 : w_max_[i];
}

void RotorBank::update_motors(double dt_s) {
  if (dt_s != keep_dt_s_) {  // the lag factor depends on dt only: one exp per rotor per run
    keep_.resize(speed_.size());
    // A zero time constant means an ideal motor that follows its command at once.
    for (std::size_t i = 0; i < speed_.size(); ++i)
      keep_[i] = time_constant_[i] > 0.0 ? std::exp(-dt_s / time_constant_[i]) : 0.0;
    keep_dt_s_ = dt_s;
  }
  const double inv_dt = 1.0 / dt_s;
  double power_W = 0.0;
  for (std::size_t i = 0; i < speed_.size(); ++i) {
    const double target = std::clamp(command_[i], lower_[i], upper_[i]);
    const double before = speed_[i];
    const double after = target + (before - target) * keep_[i];
    speed_[i] = after;
    accel_[i] = (after - before) * inv_dt;
    power_W += (drag_coeff_[i] * after + friction_coeff_[i]) * after * after;
  }
  shaft_energy_J_ += power_W * dt_s;
}

Eigen::Vector3d RotorBank::friction_torque_B(std::size_t begin, std::size_t end) const {
  double tx = 0, ty = 0, tz = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double t = -spin_[i] * friction_coeff_[i] * speed_[i];
    tx += t * axis_x_[i];
    ty += t * axis_y_[i];
    tz += t * axis_z_[i];
  }
  return Eigen::Vector3d(tx, ty, tz);
}

Wrench RotorBank::body_wrench(std::size_t begin, std::size_t end, const Eigen::Vector3d& omega_B) const {
  // The hot loop of a 4096-rotor body: sums of per-rotor products over plain arrays. The
  // gyroscopic terms -omega x (h_i a_i) sum to -omega x (sum h_i a_i), one cross product per
  // body; the thrust moments use the constant arms r_i x a_i. (An `omp simd` reduction here
  // measured three times slower on baseline x86-64: left scalar.)
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0, hx = 0, hy = 0, hz = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double w = speed_[i];
    const double thrust = thrust_coeff_[i] * w * w;
    // Reaction and friction oppose the spin; the spin-up torque opposes the rotor's acceleration.
    const double s = spin_[i];
    const double axial = -s * ((drag_coeff_[i] * w + friction_coeff_[i]) * w + inertia_[i] * accel_[i]);
    const double h = s * inertia_[i] * w;  // the rotor's angular momentum along its axis
    fx += thrust * axis_x_[i];
    fy += thrust * axis_y_[i];
    fz += thrust * axis_z_[i];
    tx += thrust * arm_x_[i] + axial * axis_x_[i];
    ty += thrust * arm_y_[i] + axial * axis_y_[i];
    tz += thrust * arm_z_[i] + axial * axis_z_[i];
    hx += h * axis_x_[i];
    hy += h * axis_y_[i];
    hz += h * axis_z_[i];
  }
  const Eigen::Vector3d gyroscopic = -omega_B.cross(Eigen::Vector3d(hx, hy, hz));
  return Wrench{Eigen::Vector3d(fx, fy, fz), Eigen::Vector3d(tx, ty, tz) + gyroscopic};
}

}  // namespace ftasim::engine
