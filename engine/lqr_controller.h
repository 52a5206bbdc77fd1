// An LQR on the linearised hover model with the body wrench as input, and the Riccati solver it needs.
#pragma once

#include <span>

#include <Eigen/Core>

#include "assembly/allocation.h"
#include "assembly/linearization.h"
#include "engine/pid_controller.h"
#include "engine/scenario.h"

namespace ftasim::engine {

// The stabilising solution P of A^T P + P A - P B R^-1 B^T P + Q = 0 (Q symmetric positive
// semi-definite, R symmetric positive definite, (A, B) stabilisable, no unobservable mode of
// (Q, A) on the imaginary axis). Method: the stable invariant subspace of the Hamiltonian
// [A, -B R^-1 B^T; -Q, -A^T] from a complex Schur form reordered by unitary swaps of adjacent
// eigenvalues, P = U21 U11^-1, then Newton-Kleinman steps (one Lyapunov solve each, by Kronecker
// products: meant for the dozen states of a rigid body) polish it to rounding. Throws
// std::invalid_argument when there is no stabilising solution.
Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R);

// The weights live in the scenario Spec (`controller.lqr`).
using LqrWeights = scenario::LqrSpec;

// The design: the wrench-input hover model, its weights, the Riccati solution and the gain.
struct LqrDesign {
  assembly::StateMatrix A = assembly::StateMatrix::Zero();
  assembly::WrenchInputMatrix B = assembly::WrenchInputMatrix::Zero();
  assembly::StateMatrix Q = assembly::StateMatrix::Zero();
  Eigen::Matrix4d R = Eigen::Matrix4d::Zero();
  assembly::StateMatrix P = assembly::StateMatrix::Zero();
  Eigen::Matrix<double, 4, assembly::kStates> K = Eigen::Matrix<double, 4, assembly::kStates>::Zero();
};

// The torque about each body axis the rotors add around hover when each rotor moves, in the
// helpful direction, by its symmetric headroom min(F0 - lower, upper - F0, F0) in F = w^2 (F0:
// the allocator's minimum-norm hover). A failed rotor ([0, 0]) adds nothing.
Eigen::Vector3d torque_authority_Nm(const assembly::Effectiveness& b, double weight_N, std::span<const double> lower_F,
                                    std::span<const double> upper_F);

// Solved in Bryson-scaled coordinates (x / x_max, u / u_max, so Q = R = 1), which keeps the
// Hamiltonian well conditioned from a 0.7 kg module to a 4096-rotor assembly.
LqrDesign design_hover_lqr(const LqrWeights& weights, double mass_kg, const Eigen::Matrix3d& inertia_B,
                           const Eigen::Vector3d& torque_authority_Nm);

// State feedback u = (m g, 0, 0, 0) - K x_err on the hover model whose inputs are the body
// wrench (dT along body z, dMx, dMy, dMz): 12 x 4 whatever the rotor count, the allocator then
// maps the wrench onto the rotors.
//
// Why this is the rotor-input LQR when the allocation is exact: with E the 4 x R wrench Jacobian
// (B_rotor = B E) and rotor weights R_r, the cheapest dw giving a wrench du costs
// du^T (E R_r^-1 E^T)^-1 du and directions in E's null space move no state, so the rotor LQR is
// the wrench LQR with R = (E R_r^-1 E^T)^-1 (the same Riccati equation, the same P) followed by
// the weighted minimum-norm allocation dw = R_r^-1 E^T (E R_r^-1 E^T)^-1 du, which is what the
// allocator returns to first order (it minimises sum (F_j - F_pref)^2, i.e. R_r = diag(4 w_j^2)).
// Here R comes from Bryson's rule on the wrench itself, and saturation and failed rotors are the
// allocator's business, so the gain needs no redesign when a rotor fails.
//
// Error state: the com and attitude relative to the setpoint's, expressed in the setpoint's
// heading frame Rz(psi_sp), and the velocity relative to the setpoint's velocity_W, in body
// axes. The hover model is the same at every heading (gravity is along z), so one gain tracks
// any yaw, and the yaw error wraps through the relative rotation.
class LqrController {
 public:
  // com_G: the centre of mass relative to the geometric centre (ControlState and Setpoint give
  // geometric-centre positions; the model's position is the com's). Throws std::invalid_argument
  // when a weight is not positive or an axis has no torque authority.
  LqrController(const LqrWeights& weights, double mass_kg, const Eigen::Matrix3d& inertia_B, const Eigen::Vector3d& com_G,
                const Eigen::Vector3d& torque_authority_Nm);

  // Thrust along body z [N] and torques about the body axes at the com [N m], as CascadedPid (stateless:
  // nothing is carried from one update to the next).
  // Attitude guidance holds the altitude and tracks the attitude as a reference on the angle
  // states (the horizontal position and velocity errors are left out), with the hover thrust
  // divided by the commanded tilt's cosine.
  Eigen::Vector4d update(const ControlState& s, const Setpoint& sp) const;

  // The error state x_err that update() feeds back.
  assembly::StateVector error_state(const ControlState& s, const Setpoint& sp) const;
  const LqrDesign& design() const { return design_; }

 private:
  LqrDesign design_;
  double mass_kg_;
  Eigen::Vector3d com_G_;
};

}  // namespace ftasim::engine
