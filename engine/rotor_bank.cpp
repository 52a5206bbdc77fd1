// RotorBank: motor lag and per-body rotor wrench over structure-of-arrays.
#include "engine/rotor_bank.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/partial_sums.h"

namespace ftasim::engine {

std::size_t RotorBank::add_body(std::span<const assembly::Rotor> rotors, const Eigen::Vector3d& com_m,
                                const assembly::RotorSpec& spec, std::span<const RotorTruth> truth) {
  if (!truth.empty() && truth.size() != rotors.size()) throw std::invalid_argument("one RotorTruth per rotor, or none");
  const std::size_t first = size();
  for (std::size_t j = 0; j < rotors.size(); ++j) {
    const assembly::Rotor& r = rotors[j];
    const RotorTruth t = truth.empty() ? RotorTruth{} : truth[j];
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
    spin_drag_.push_back(static_cast<double>(r.spin) * (spec.k_drag_Nm_per_rad2s2 * t.torque_factor));
    spin_friction_.push_back(static_cast<double>(r.spin) * spec.k_friction_Nm_s_per_rad);
    spin_inertia_.push_back(static_cast<double>(r.spin) * spec.inertia_kgm2);
    thrust_coeff_.push_back(r.efficiency * (spec.k_thrust_N_per_rad2s2 * t.thrust_factor));
    drag_coeff_.push_back(spec.k_drag_Nm_per_rad2s2 * t.torque_factor);
    friction_coeff_.push_back(spec.k_friction_Nm_s_per_rad);
    inertia_.push_back(spec.inertia_kgm2);
    time_constant_.push_back(spec.motor_time_constant_s * t.time_constant_factor);
    w_min_.push_back(spec.speed_min_rad_s);
    w_max_.push_back(spec.speed_max_rad_s);
    keep_.push_back(0.0);  // sized with the others: prepare_lag then fills it without allocating
    rotor_id_.push_back(r.id.value);
  }
  return first;
}

RotorState RotorBank::initial_state() const {
  const std::size_t n = size();
  RotorState s;
  // Each array's capacity 8 doubles (a cache line) more than the one before, so that arrays of a
  // power-of-two rotor count that the hot loops read together do not start on the same cache
  // sets (back-to-back allocations of 4096 doubles would, 32 kB apart). Measured on hover 5
  // (4096 rotors), pinned, best of 5 x 3 s: 2.5 % of the step without the stagger, 0.7 % with it,
  // against the bank that grew its arrays one rotor at a time (docs/performance.md).
  std::size_t pad = 0;
  for (auto* a : {&s.speed_rad_s, &s.speed_sq_rad2_s2, &s.command_rad_s, &s.accel_rad_s2, &s.lower_rad_s, &s.upper_rad_s})
    a->reserve(n + (pad += 8));
  s.speed_rad_s.assign(n, 0.0);
  s.speed_sq_rad2_s2.assign(n, 0.0);
  s.command_rad_s.assign(n, 0.0);
  s.accel_rad_s2.assign(n, 0.0);
  s.lower_rad_s.assign(w_min_.begin(), w_min_.end());
  s.upper_rad_s.assign(w_max_.begin(), w_max_.end());
  s.stopped.assign(n, 0);
  s.fault.assign(n, kNoFault);
  s.known.assign(n, kNoFault);
  s.thrust_factor.assign(n, 1.0);
  s.known_speed_rad_s.assign(n, 0.0);
  s.known_factor.assign(n, 1.0);
  return s;
}

RotorState RotorBank::take_state(const RotorBank& old, const RotorState& o) const {
  RotorState s = initial_state();
  std::int32_t max_id = -1;
  for (const std::int32_t id : old.rotor_id_) max_id = std::max(max_id, id);
  std::vector<std::int64_t> old_index(static_cast<std::size_t>(max_id + 1), -1);
  for (std::size_t i = 0; i < old.size(); ++i) old_index[static_cast<std::size_t>(old.rotor_id_[i])] = static_cast<std::int64_t>(i);
  for (std::size_t i = 0; i < size(); ++i) {
    const std::int32_t id = rotor_id_[i];
    if (id > max_id || old_index[static_cast<std::size_t>(id)] < 0) continue;
    const auto j = static_cast<std::size_t>(old_index[static_cast<std::size_t>(id)]);
    s.take_rotor(i, o, j);
  }
  s.shaft_energy_J = o.shaft_energy_J;
  s.bounds_version = o.bounds_version + 1;  // the bodies' cached squared bounds must be rebuilt
  return s;
}

void RotorBank::apply_fault(RotorState& s, std::size_t i, RotorFault mode, double speed_rad_s, double factor) const {
  ++s.bounds_version;
  s.fault[i] = mode;
  s.thrust_factor[i] = mode == kFaultDegraded ? factor : 1.0;
  double lo = w_min_[i], hi = w_max_[i];
  if (mode == kFaultOff) lo = hi = 0.0;
  if (mode == kFaultStuck) lo = hi = std::isnan(speed_rad_s) ? s.speed_rad_s[i] : speed_rad_s;
  if (s.stopped[i]) lo = hi = 0.0;
  s.lower_rad_s[i] = lo;
  s.upper_rad_s[i] = hi;
  s.set_command(i, s.command_rad_s[i]);  // the command stays within the new bounds
}

void RotorBank::detect_fault(RotorState& s, std::size_t i) const {
  ++s.bounds_version;
  s.known[i] = s.fault[i];
  s.known_speed_rad_s[i] = s.fault[i] == kFaultStuck ? s.upper_rad_s[i] : 0.0;
  s.known_factor[i] = s.thrust_factor[i];
}

void RotorBank::set_failed(RotorState& s, std::size_t i, bool failed) const {
  apply_fault(s, i, failed ? kFaultOff : kNoFault, 0.0, 1.0);
  detect_fault(s, i);
}

void RotorBank::prepare_lag(double dt_s) {
  if (dt_s == keep_dt_s_) return;  // the lag factor depends on dt only: one exp per rotor per run
  keep_.resize(size());
  // A zero time constant means an ideal motor that follows its command at once.
  for (std::size_t i = 0; i < size(); ++i)
    keep_[i] = time_constant_[i] > 0.0 ? std::exp(-dt_s / time_constant_[i]) : 0.0;
  keep_dt_s_ = dt_s;
}

namespace {

// Element access that is the same for one double and for four lanes.
inline double load_as(double, const std::vector<double>& a, std::size_t i) { return a[i]; }
inline Lanes load_as(Lanes, const std::vector<double>& a, std::size_t i) { return load_lanes(a.data() + i); }
inline void store_to(std::vector<double>& a, std::size_t i, double v) { a[i] = v; }
inline void store_to(std::vector<double>& a, std::size_t i, Lanes v) { store_lanes(a.data() + i, v); }

}  // namespace

void RotorSums::add(const RotorSums& o) {
  fx += o.fx, fy += o.fy, fz += o.fz, tx += o.tx, ty += o.ty, tz += o.tz;
  hx += o.hx, hy += o.hy, hz += o.hz, power_W += o.power_W;
}

Wrench RotorSums::total(const Eigen::Vector3d& omega_B) const {
  // The gyroscopic terms -omega x (h_i a_i) sum to -omega x (sum h_i a_i): one cross product.
  const Eigen::Vector3d h(lanes_total(hx), lanes_total(hy), lanes_total(hz));
  return Wrench{Eigen::Vector3d(lanes_total(fx), lanes_total(fy), lanes_total(fz)),
                Eigen::Vector3d(lanes_total(tx), lanes_total(ty), lanes_total(tz)) - omega_B.cross(h)};
}

namespace {
// The accumulators of one pass, a local of the loop apart from the RotorSums it returns (which
// lives in the caller's memory), so that the compiler may keep them in registers.
struct Accumulators {
  Lanes fx{}, fy{}, fz{}, tx{}, ty{}, tz{}, hx{}, hy{}, hz{};
};
}  // namespace

// The per-rotor arithmetic, written once for a single rotor (V = double, added into lane l) and
// for four rotors at once (V = Lanes, i the first of them).
struct RotorBank::Kernel {
  // The motor lag over one step; returns the new speed, sets w^2 and dw/dt.
  template <class V>
  static V lag(const RotorBank& r, RotorState& s, std::size_t i, double inv_dt, V& w2, V& a) {
    const V target = load_as(V{}, s.command_rad_s, i);  // within the bounds: set_command clamps
    const V before = load_as(V{}, s.speed_rad_s, i);
    const V w = target + (before - target) * load_as(V{}, r.keep_, i);
    w2 = w * w;
    a = (w - before) * inv_dt;
    store_to(s.speed_rad_s, i, w);
    store_to(s.speed_sq_rad2_s2, i, w2);
    store_to(s.accel_rad_s2, i, a);
    return w;
  }

  // s (k_D w^2 + k_F w): reaction and bearing friction, signed by the spin. The callers pass w^2
  // times the rotor's thrust factor (1, or a degraded rotor's), which scales thrust and reaction.
  template <class V>
  static V reaction(const RotorBank& r, std::size_t i, V w, V w2) {
    return load_as(V{}, r.spin_drag_, i) * w2 + load_as(V{}, r.spin_friction_, i) * w;
  }

  // Thrust along the axis with the constant arm r_i x a_i; reaction, friction and spin-up torque
  // (I_r dw/dt) along the axis against the spin; h = s I_r w, the rotor's angular momentum.
  template <class V, class Add>
  static void wrench(const RotorBank& r, std::size_t i, V w, V w2, V a, V react, Add&& add) {
    const V thrust = load_as(V{}, r.thrust_coeff_, i) * w2;
    const V spin_inertia = load_as(V{}, r.spin_inertia_, i);
    const V axial = -(react + spin_inertia * a);
    const V h = spin_inertia * w;
    const V ax = load_as(V{}, r.axis_x_, i), ay = load_as(V{}, r.axis_y_, i), az = load_as(V{}, r.axis_z_, i);
    add(&Accumulators::fx, thrust * ax);
    add(&Accumulators::fy, thrust * ay);
    add(&Accumulators::fz, thrust * az);
    add(&Accumulators::tx, thrust * load_as(V{}, r.arm_x_, i) + axial * ax);
    add(&Accumulators::ty, thrust * load_as(V{}, r.arm_y_, i) + axial * ay);
    add(&Accumulators::tz, thrust * load_as(V{}, r.arm_z_, i) + axial * az);
    add(&Accumulators::hx, h * ax);
    add(&Accumulators::hy, h * ay);
    add(&Accumulators::hz, h * az);
  }
};

void RotorBank::update_motors(RotorState& s, double dt_s) {
  prepare_lag(dt_s);
  const double inv_dt = 1.0 / dt_s;
  // s * s (k_D w^2 + k_F w) w: the aerodynamic and friction shaft power (s = +-1, w >= 0).
  Lanes power_W{};
  for_each_block(
      0, size(),
      [&](std::size_t i) {
        Lanes w2, a;
        const Lanes w = Kernel::lag(*this, s, i, inv_dt, w2, a);
        const Lanes w2f = w2 * load_lanes(s.thrust_factor.data() + i);
        power_W += load_lanes(spin_.data() + i) * Kernel::reaction(*this, i, w, w2f) * w;
      },
      [&](std::size_t i, std::size_t l) {
        double w2, a;
        const double w = Kernel::lag(*this, s, i, inv_dt, w2, a);
        power_W[l] += spin_[i] * Kernel::reaction(*this, i, w, w2 * s.thrust_factor[i]) * w;
      });
  s.shaft_energy_J += lanes_total(power_W) * dt_s;
}

Wrench RotorBank::advance(RotorState& s, std::size_t begin, std::size_t end, double dt_s,
                          const Eigen::Vector3d& omega_B) {
  prepare_lag(dt_s);
  const RotorSums sums = advance_sums(s, begin, end, dt_s);
  s.add_shaft_energy(sums.energy_J(dt_s));
  return sums.total(omega_B);
}

RotorSums RotorBank::advance_sums(RotorState& s, std::size_t begin, std::size_t end, double dt_s) const {
  // update_motors and body_wrench fused: the same arithmetic as the two in turn, one pass.
  const double inv_dt = 1.0 / dt_s;
  Accumulators sums;
  Lanes power_W{};
  for_each_block(
      begin, end,
      [&](std::size_t i) {
        Lanes w2, a;
        const Lanes w = Kernel::lag(*this, s, i, inv_dt, w2, a);
        const Lanes w2f = w2 * load_lanes(s.thrust_factor.data() + i);  // a degraded rotor's share
        const Lanes react = Kernel::reaction(*this, i, w, w2f);
        power_W += load_lanes(spin_.data() + i) * react * w;
        Kernel::wrench(*this, i, w, w2f, a, react, [&](Lanes Accumulators::*sum, Lanes v) { sums.*sum += v; });
      },
      [&](std::size_t i, std::size_t l) {
        double w2, a;
        const double w = Kernel::lag(*this, s, i, inv_dt, w2, a);
        const double w2f = w2 * s.thrust_factor[i];
        const double react = Kernel::reaction(*this, i, w, w2f);
        power_W[l] += spin_[i] * react * w;
        Kernel::wrench(*this, i, w, w2f, a, react, [&](Lanes Accumulators::*sum, double v) { (sums.*sum)[l] += v; });
      });
  RotorSums out;
  out.fx = sums.fx, out.fy = sums.fy, out.fz = sums.fz, out.tx = sums.tx, out.ty = sums.ty, out.tz = sums.tz;
  out.hx = sums.hx, out.hy = sums.hy, out.hz = sums.hz, out.power_W = power_W;
  return out;
}

Wrench RotorBank::body_wrench(const RotorState& s, std::size_t begin, std::size_t end,
                              const Eigen::Vector3d& omega_B) const {
  Accumulators acc;
  auto& sums = acc;
  for_each_block(
      begin, end,
      [&](std::size_t i) {
        const Lanes w = load_lanes(s.speed_rad_s.data() + i),
                    w2 = load_lanes(s.speed_sq_rad2_s2.data() + i) * load_lanes(s.thrust_factor.data() + i);
        Kernel::wrench(*this, i, w, w2, load_lanes(s.accel_rad_s2.data() + i), Kernel::reaction(*this, i, w, w2),
                       [&](Lanes Accumulators::*sum, Lanes v) { sums.*sum += v; });
      },
      [&](std::size_t i, std::size_t l) {
        const double w = s.speed_rad_s[i], w2 = s.speed_sq_rad2_s2[i] * s.thrust_factor[i];
        Kernel::wrench(*this, i, w, w2, s.accel_rad_s2[i], Kernel::reaction(*this, i, w, w2),
                       [&](Lanes Accumulators::*sum, double v) { (sums.*sum)[l] += v; });
      });
  RotorSums out;
  out.fx = acc.fx, out.fy = acc.fy, out.fz = acc.fz, out.tx = acc.tx, out.ty = acc.ty, out.tz = acc.tz;
  out.hx = acc.hx, out.hy = acc.hy, out.hz = acc.hz;
  return out.total(omega_B);
}

void RotorBank::rotor_load(const RotorState& s, std::size_t i, const Eigen::Vector3d& omega_B, Eigen::Vector3d& force_B,
                           Eigen::Vector3d& couple_B) const {
  Accumulators acc;
  const double w = s.speed_rad_s[i], w2 = s.speed_sq_rad2_s2[i] * s.thrust_factor[i];
  Kernel::wrench(*this, i, w, w2, s.accel_rad_s2[i], Kernel::reaction(*this, i, w, w2),
                 [&](Lanes Accumulators::*sum, double v) { (acc.*sum)[0] += v; });
  force_B = Eigen::Vector3d(acc.fx[0], acc.fy[0], acc.fz[0]);
  // The kernel's torque holds the thrust's moment about the com (the arm): what remains is the couple.
  const Eigen::Vector3d arm(arm_x_[i], arm_y_[i], arm_z_[i]);
  const Eigen::Vector3d h(acc.hx[0], acc.hy[0], acc.hz[0]);
  const double thrust = force_B.dot(Eigen::Vector3d(axis_x_[i], axis_y_[i], axis_z_[i]));
  couple_B = Eigen::Vector3d(acc.tx[0], acc.ty[0], acc.tz[0]) - thrust * arm - omega_B.cross(h);
}

Eigen::Vector3d RotorBank::friction_torque_B(const RotorState& s, std::size_t begin, std::size_t end) const {
  Lanes tx{}, ty{}, tz{};
  for_each_block(
      begin, end,
      [&](std::size_t i) {
        const Lanes t = -load_lanes(spin_friction_.data() + i) * load_lanes(s.speed_rad_s.data() + i);
        tx += t * load_lanes(axis_x_.data() + i);
        ty += t * load_lanes(axis_y_.data() + i);
        tz += t * load_lanes(axis_z_.data() + i);
      },
      [&](std::size_t i, std::size_t l) {
        const double t = -spin_friction_[i] * s.speed_rad_s[i];
        tx[l] += t * axis_x_[i];
        ty[l] += t * axis_y_[i];
        tz[l] += t * axis_z_[i];
      });
  return Eigen::Vector3d(lanes_total(tx), lanes_total(ty), lanes_total(tz));
}

}  // namespace ftasim::engine
