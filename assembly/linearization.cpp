// Analytic hover linearisation: hover speeds from the allocator, A from kinematics and gravity, B from the rotor sensitivities.
#include "assembly/linearization.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include <Eigen/Geometry>

#include "assembly/allocation.h"
#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

namespace {

// Fixed-point passes on the friction torque: each pass shrinks the error by about
// k_F / (2 k_D w0) (0.02 with the defaults), so a dozen reach rounding.
constexpr int kFrictionPasses = 30;
constexpr double kFrictionTol = 1e-14;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Thrust minus weight and the torques about the com of the full rotor model at steady speeds w.
Eigen::Vector4d hover_residual(const Rotorcraft& c, const Eigen::VectorXd& w) {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  const RotorSpec& rs = c.rotor;
  for (std::size_t j = 0; j < c.rotors.size(); ++j) {
    const Rotor& r = c.rotors[j];
    const double wj = w(static_cast<Eigen::Index>(j));
    const Eigen::Vector3d thrust = r.efficiency * rs.k_thrust_N_per_rad2s2 * wj * wj * r.axis;
    force += thrust;
    torque += (r.pos_m - c.mass.com_m).cross(thrust) -
              r.spin * (rs.k_drag_Nm_per_rad2s2 * wj * wj + rs.k_friction_Nm_s_per_rad * wj) * r.axis;
  }
  return Eigen::Vector4d(force.z() - c.mass.mass_kg * kGravity_m_s2, torque.x(), torque.y(), torque.z());
}

ModuleSpec module_of_level(const ModuleSpec& spec, int level) {
  ModuleSpec m = spec;
  m.latch.mode = latch_on(spec.latch, level) ? LatchMode::On : LatchMode::Off;
  return m;
}

}  // namespace

const char* state_name(int i) {
  static constexpr std::array<const char*, kStates> names = {"x", "y", "z", "phi", "theta", "psi",
                                                             "u", "v", "w", "p",   "q",     "r"};
  return names[static_cast<std::size_t>(i)];
}

Rotorcraft assembly_rotorcraft(const ModuleSpec& spec, int level) {
  return Rotorcraft{assembly_mass(spec, level).total, assembly_rotors(spec, level), spec.rotor};
}

HoverPoint hover_point(const Rotorcraft& craft, const HoverOptions& options) {
  const std::size_t n = craft.rotors.size();
  const RotorSpec& rs = craft.rotor;
  assert(options.preferred_F.empty() || options.preferred_F.size() == n);
  assert(options.lower_F.size() == options.upper_F.size());
  assert(options.lower_F.empty() || options.lower_F.size() == n);
  std::vector<double> lower = options.lower_F, upper = options.upper_F;
  if (lower.empty()) {
    lower.assign(n, rs.speed_min_rad_s * rs.speed_min_rad_s);
    upper.assign(n, rs.speed_max_rad_s * rs.speed_max_rad_s);
  }
  std::vector<double> preferred = options.preferred_F;
  if (preferred.empty()) preferred.assign(n, 0.0);

  Allocator allocator(effectiveness_matrix(craft.rotors, craft.mass.com_m, rs.k_thrust_N_per_rad2s2,
                                           rs.k_drag_Nm_per_rad2s2));
  std::vector<double> f(n, 0.0);
  HoverPoint hp;
  hp.speed_rad_s = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  const double weight_N = craft.mass.mass_kg * kGravity_m_s2;
  for (int pass = 0; pass < kFrictionPasses; ++pass) {
    // The rotors' reaction torques must cancel the friction torques -s_j k_F w_j as well.
    double friction_Nm = 0.0;
    for (std::size_t j = 0; j < n; ++j)
      friction_Nm += craft.rotors[j].spin * rs.k_friction_Nm_s_per_rad * hp.speed_rad_s(static_cast<Eigen::Index>(j));
    const AllocationResult r = allocator.allocate(Eigen::Vector4d(weight_N, 0, 0, friction_Nm), lower, upper, preferred, f);
    hp.feasible = !r.saturated;
    double change = 0.0, largest = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double w = std::sqrt(std::max(f[j], 0.0));
      const auto i = static_cast<Eigen::Index>(j);
      change = std::max(change, std::abs(w - hp.speed_rad_s(i)));
      largest = std::max(largest, w);
      hp.speed_rad_s(i) = w;
    }
    if (change <= kFrictionTol * largest) break;
  }
  hp.residual = hover_residual(craft, hp.speed_rad_s);
  return hp;
}

HoverPoint per_module_hover(const ModuleSpec& spec, int level) {
  const ModuleSpec module = module_of_level(spec, level);
  const HoverPoint one = hover_point(assembly_rotorcraft(module, 0));
  const std::int64_t modules = modules_in_level(level);
  HoverPoint hp;
  hp.feasible = one.feasible;
  hp.speed_rad_s = one.speed_rad_s.replicate(modules, 1);
  hp.residual = hover_residual(assembly_rotorcraft(spec, level), hp.speed_rad_s);
  return hp;
}

WrenchJacobian hover_wrench_jacobian(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s) {
  const RotorSpec& rs = craft.rotor;
  WrenchJacobian d(6, static_cast<Eigen::Index>(craft.rotors.size()));
  for (std::size_t j = 0; j < craft.rotors.size(); ++j) {
    const Rotor& r = craft.rotors[j];
    const auto col = static_cast<Eigen::Index>(j);
    const double w0 = w0_rad_s(col);
    const Eigen::Vector3d dthrust = 2.0 * r.efficiency * rs.k_thrust_N_per_rad2s2 * w0 * r.axis;
    d.block<3, 1>(0, col) = dthrust;
    d.block<3, 1>(3, col) = (r.pos_m - craft.mass.com_m).cross(dthrust) -
                            r.spin * (2.0 * rs.k_drag_Nm_per_rad2s2 * w0 + rs.k_friction_Nm_s_per_rad) * r.axis;
  }
  return d;
}

StateMatrix rigid_hover_state_matrix() {
  StateMatrix a = StateMatrix::Zero();
  a.block<3, 3>(kPosX, kVelU).setIdentity();  // d xi/dt = R V, R = 1 at hover
  a.block<3, 3>(kRoll, kRateP).setIdentity();  // d eta/dt = W(eta) Omega, W = 1 at eta = 0
  // R^T (0, 0, -g) = g (sin theta, -cos theta sin phi, -cos theta cos phi).
  a(kVelU, kPitch) = kGravity_m_s2;
  a(kVelV, kRoll) = -kGravity_m_s2;
  return a;
}

StateMatrix hover_state_matrix(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s) {
  StateMatrix a = rigid_hover_state_matrix();
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < craft.rotors.size(); ++j) {
    const Rotor& r = craft.rotors[j];
    h += r.spin * craft.rotor.inertia_kgm2 * w0_rad_s(static_cast<Eigen::Index>(j)) * r.axis;
  }
  a.block<3, 3>(kRateP, kRateP) = craft.mass.inertia_kgm2.inverse() * skew(h);
  return a;
}

InputMatrix input_matrix(const WrenchJacobian& d, double mass_kg, const Eigen::Matrix3d& inertia_kgm2) {
  InputMatrix b = InputMatrix::Zero(kStates, d.cols());
  b.middleRows<3>(kVelU) = d.topRows<3>() / mass_kg;
  b.middleRows<3>(kRateP) = inertia_kgm2.inverse() * d.bottomRows<3>();
  return b;
}

WrenchInputMatrix hover_wrench_input_matrix(double mass_kg, const Eigen::Matrix3d& inertia_kgm2) {
  WrenchInputMatrix b = WrenchInputMatrix::Zero();
  b(kVelW, 0) = 1.0 / mass_kg;
  b.block<3, 3>(kRateP, 1) = inertia_kgm2.inverse();
  return b;
}

HoverLinearization linearize_hover_at(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s) {
  HoverLinearization lin;
  lin.hover.speed_rad_s = w0_rad_s;
  lin.hover.residual = hover_residual(craft, w0_rad_s);
  lin.hover.feasible = true;
  lin.A = hover_state_matrix(craft, w0_rad_s);
  lin.B = input_matrix(hover_wrench_jacobian(craft, w0_rad_s), craft.mass.mass_kg, craft.mass.inertia_kgm2);
  return lin;
}

HoverLinearization linearize_hover(const Rotorcraft& craft, const HoverOptions& options) {
  const HoverPoint hp = hover_point(craft, options);
  HoverLinearization lin = linearize_hover_at(craft, hp.speed_rad_s);
  lin.hover = hp;
  return lin;
}

RecursiveHoverModel recursive_hover_model(const ModuleSpec& spec, int level) {
  const ModuleSpec module = module_of_level(spec, level);
  const Rotorcraft craft = assembly_rotorcraft(module, 0);
  const HoverPoint hp = hover_point(craft);
  RecursiveHoverModel m;
  m.jacobian = hover_wrench_jacobian(craft, hp.speed_rad_s);
  m.mass_kg = craft.mass.mass_kg;
  m.inertia_kgm2 = craft.mass.inertia_kgm2;
  const double r_m = module_geometry(module).module_circumradius_m;
  const auto& p = vertex_directions();
  for (int k = 0; k < level; ++k) {
    // Sub-assembly i takes module-id digit i at this level, so its rotors are the i-th block.
    const Eigen::Index cols = m.jacobian.cols();
    WrenchJacobian next(6, 4 * cols);
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d d_m = std::ldexp(r_m, k) * p[static_cast<std::size_t>(i)];
      auto block = next.middleCols(i * cols, cols);
      block = m.jacobian;
      block.bottomRows<3>() += skew(d_m) * m.jacobian.topRows<3>();
      inertia += m.inertia_kgm2 + parallel_axis_kgm2(m.mass_kg, d_m);
    }
    m.jacobian = std::move(next);
    m.mass_kg *= 4.0;
    m.inertia_kgm2 = inertia;
  }
  m.B = input_matrix(m.jacobian, m.mass_kg, m.inertia_kgm2);
  return m;
}

}  // namespace ftasim::assembly
