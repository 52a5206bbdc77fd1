// Finite-difference linearisation of the engine's rigid-body dynamics (rotor bank, drag, gravity, Newton-Euler).
#include "engine/linearize.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "engine/drag.h"

namespace ftasim::engine {

namespace {
using assembly::kGravity_m_s2;
using assembly::StateMatrix;
using assembly::StateVector;
}  // namespace

BodyDynamics::BodyDynamics(const BodyModel& body, const assembly::ModuleSpec& module)
    : mass_kg_(body.mass_kg()),
      inertia_kgm2_(body.mass_G.inertia_kgm2),
      inertia_inv_(body.mass_G.inertia_kgm2.inverse()),
      module_centres_B_(body.module_centres_B),
      drag_(module.drag) {
  bank_.add_body(body.rotors, body.mass_G.com_m, module.rotor);
  rotors_ = bank_.initial_state();
}

StateVector BodyDynamics::derivative(const StateVector& x, const Eigen::VectorXd& w_rad_s) {
  // set_speed records no dw/dt: steady rotors, no spin-up torque.
  for (Eigen::Index j = 0; j < w_rad_s.size(); ++j) rotors_.set_speed(static_cast<std::size_t>(j), w_rad_s(j));
  const double phi = x(assembly::kRoll), theta = x(assembly::kPitch), psi = x(assembly::kYaw);
  const Eigen::Vector3d v_B = x.segment<3>(assembly::kVelU);
  const Eigen::Vector3d omega_B = x.segment<3>(assembly::kRateP);
  const double sp = std::sin(phi), cp = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  const double ss = std::sin(psi), cs = std::cos(psi);
  Eigen::Matrix3d R_WB;  // Rz(psi) Ry(theta) Rx(phi)
  R_WB << cs * ct, cs * st * sp - ss * cp, cs * st * cp + ss * sp,  //
      ss * ct, ss * st * sp + cs * cp, ss * st * cp - cs * sp,      //
      -st, ct * sp, ct * cp;

  const Wrench rotor = bank_.body_wrench(rotors_, 0, bank_.size(), omega_B);
  const Wrench drag = body_drag(module_centres_B_, drag_, v_B, omega_B);
  const Eigen::Vector3d gravity_B = R_WB.transpose() * Eigen::Vector3d(0, 0, -kGravity_m_s2);

  StateVector dx;
  dx.segment<3>(assembly::kPosX) = R_WB * v_B;
  // Z-Y-X Euler rates from body rates.
  const double p = omega_B.x(), q = omega_B.y(), r = omega_B.z();
  dx(assembly::kRoll) = p + (q * sp + r * cp) * st / ct;
  dx(assembly::kPitch) = q * cp - r * sp;
  dx(assembly::kYaw) = (q * sp + r * cp) / ct;
  dx.segment<3>(assembly::kVelU) = -omega_B.cross(v_B) + gravity_B + (rotor.force_B + drag.force_B) / mass_kg_;
  dx.segment<3>(assembly::kRateP) =
      inertia_inv_ * (rotor.torque_B + drag.torque_B - omega_B.cross(inertia_kgm2_ * omega_B));
  return dx;
}

FiniteDifferenceLinearization linearize_fd(BodyDynamics& f, const Eigen::VectorXd& w0_rad_s,
                                           const FiniteDifferenceSteps& steps) {
  FiniteDifferenceLinearization lin;
  const StateVector x0 = StateVector::Zero();
  for (int i = 0; i < assembly::kStates; ++i) {
    StateVector plus = x0, minus = x0;
    plus(i) += steps.state;
    minus(i) -= steps.state;
    lin.A.col(i) = (f.derivative(plus, w0_rad_s) - f.derivative(minus, w0_rad_s)) / (2.0 * steps.state);
  }
  const Eigen::Index n = w0_rad_s.size();
  lin.B.resize(assembly::kStates, n);
  Eigen::VectorXd w = w0_rad_s;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = std::max(steps.input_fraction * w0_rad_s(j), 1.0);
    w(j) = w0_rad_s(j) + h;
    const StateVector up = f.derivative(x0, w);
    w(j) = w0_rad_s(j) - h;
    const StateVector down = f.derivative(x0, w);
    w(j) = w0_rad_s(j);
    lin.B.col(j) = (up - down) / (2.0 * h);
  }
  return lin;
}

double max_rel_diff(const StateMatrix& a_fd, const StateMatrix& a_an, const assembly::InputMatrix& b_fd,
                    const assembly::InputMatrix& b_an) {
  const double a = (a_fd - a_an).cwiseAbs().maxCoeff() / a_an.cwiseAbs().maxCoeff();
  const double b = (b_fd - b_an).cwiseAbs().maxCoeff() / b_an.cwiseAbs().maxCoeff();
  return std::max(a, b);
}

assembly::Rotorcraft rotorcraft_of(const BodyModel& body, const assembly::RotorSpec& rotor) {
  return assembly::Rotorcraft{body.mass_G, body.rotors, rotor};
}

LinearizationCheck check_hover_linearization(const BodyModel& body, const assembly::ModuleSpec& module,
                                             const assembly::HoverOptions& options,
                                             const FiniteDifferenceSteps& steps) {
  LinearizationCheck c;
  c.analytic = assembly::linearize_hover(rotorcraft_of(body, module.rotor), options);
  BodyDynamics f(body, module);
  const Eigen::VectorXd& w0 = c.analytic.hover.speed_rad_s;
  c.fd = linearize_fd(f, w0, steps);
  c.max_rel_diff = max_rel_diff(c.fd.A, c.analytic.A, c.fd.B, c.analytic.B);
  c.hover_derivative = f.derivative(StateVector::Zero(), w0);
  return c;
}

}  // namespace ftasim::engine
