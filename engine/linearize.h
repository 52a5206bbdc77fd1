// Finite differences of the engine's own continuous-time body dynamics around hover, checked against assembly/linearization.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/linearization.h"
#include "assembly/module_spec.h"
#include "engine/body_model.h"
#include "engine/rotor_bank.h"

namespace ftasim::engine {

// x_dot = f(x, w) of one rigid body, state as assembly/linearization.h (com position, Z-Y-X Euler
// angles, body velocity, body rates), with the engine's force models: RotorBank::body_wrench at
// steady rotor speeds (dw/dt = 0), body_drag, gravity and Newton-Euler about the com with the
// body's full inertia (omega x I omega included). Not a Bullet step: its integrator would put a
// dt-dependent error into every derivative.
class BodyDynamics {
 public:
  BodyDynamics(const BodyModel& body, const assembly::ModuleSpec& module);

  // Writes w into its own rotor bank, hence not const; w has rotor_count() entries.
  assembly::StateVector derivative(const assembly::StateVector& x, const Eigen::VectorXd& w_rad_s);
  std::size_t rotor_count() const { return bank_.size(); }

 private:
  RotorBank bank_;
  RotorState rotors_;  // the speeds of the point being evaluated
  double mass_kg_;
  Eigen::Matrix3d inertia_kgm2_, inertia_inv_;
  std::vector<Eigen::Vector3d> module_centres_B_;
  assembly::DragSpec drag_;
};

// Central-difference steps. f is exactly quadratic in each w_j at fixed x (thrust and reaction
// ~ w^2, friction and gyroscopic ~ w), so a central difference in w has no truncation error
// and a large step only lowers rounding: 1 % of w0. In x the trigonometric terms give an
// h^2/6 |f'''| error, rounding gives eps |f| / h, and drag's u|u| (odd, C^1, zero slope at rest)
// gives a bias of k h / m: h = 1e-6 keeps all three below 1e-8 of max|A| = g.
struct FiniteDifferenceSteps {
  double state = 1e-6;            // m, rad, m/s, rad/s
  double input_fraction = 1e-2;   // of each rotor's w0 (at least 1 rad/s)
};

struct FiniteDifferenceLinearization {
  assembly::StateMatrix A = assembly::StateMatrix::Zero();
  assembly::InputMatrix B;
};

// A = df/dx and B = df/dw at hover (x = 0: level, psi = 0, at rest) and rotor speeds w0.
FiniteDifferenceLinearization linearize_fd(BodyDynamics& f, const Eigen::VectorXd& w0_rad_s,
                                           const FiniteDifferenceSteps& steps = {});

// max over A and B of (largest entry-wise |fd - analytic|) / (largest |analytic| entry).
double max_rel_diff(const assembly::StateMatrix& a_fd, const assembly::StateMatrix& a_an,
                    const assembly::InputMatrix& b_fd, const assembly::InputMatrix& b_an);

// The body as assembly/linearization.h sees it: its mass properties and rotors (frame G).
assembly::Rotorcraft rotorcraft_of(const BodyModel& body, const assembly::RotorSpec& rotor);

struct LinearizationCheck {
  assembly::HoverLinearization analytic;  // at the hover the options choose
  FiniteDifferenceLinearization fd;       // at the same hover speeds
  double max_rel_diff = 0.0;
  assembly::StateVector hover_derivative = assembly::StateVector::Zero();  // f(0, w0): ~0 at a hover
};

// The analytic linearisation of the body and the finite differences of the engine's dynamics
// around the same hover, compared.
LinearizationCheck check_hover_linearization(const BodyModel& body, const assembly::ModuleSpec& module,
                                             const assembly::HoverOptions& options = {},
                                             const FiniteDifferenceSteps& steps = {});

}  // namespace ftasim::engine
