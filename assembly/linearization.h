// The analytic hover linearisation of a rotorcraft (PHYSICS.md 3) and its fractal recursion (PHYSICS.md 4).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/mass_properties.h"
#include "assembly/module_spec.h"
#include "assembly/rotor_set.h"

namespace ftasim::assembly {

// State x = [x y z phi theta psi u v w p q r]: com position (world), Z-Y-X Euler angles, body
// velocity, body rates. Inputs: rotor speed deviations dw_j [rad/s] in flat rotor order.
inline constexpr int kStates = 12;
enum StateIndex : int { kPosX = 0, kPosY, kPosZ, kRoll, kPitch, kYaw, kVelU, kVelV, kVelW, kRateP, kRateQ, kRateR };
// Short names of the states, for tables ("x", "phi", ...).
const char* state_name(int i);

using StateVector = Eigen::Matrix<double, kStates, 1>;
using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
using InputMatrix = Eigen::Matrix<double, kStates, Eigen::Dynamic>;
using WrenchInputMatrix = Eigen::Matrix<double, kStates, 4>;  // inputs dT [N], dMx, dMy, dMz [N m]
// d(force_B, torque_B about the com)/dw_j: rows force x y z [N], torque x y z [N m] per rad/s.
using WrenchJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// A rigid body carrying rotors: everything a hover linearisation needs.
struct Rotorcraft {
  MassProperties mass;        // com relative to the rotors' origin; inertia about the com, body axes
  std::vector<Rotor> rotors;  // flat order; pos_m relative to the same origin as mass.com_m
  RotorSpec rotor;            // k_T, k_D, k_F, I_r and speed bounds (one rotor type)
};

// The bare n-assembly of `spec` (latch hardware as the spec and level say), at zero attitude.
Rotorcraft assembly_rotorcraft(const ModuleSpec& spec, int level);

// Which hover to linearise about. A Tetracopter has exactly one (four rotors, four equations);
// an assembly has a whole family, so the choice is explicit.
struct HoverOptions {
  // F_j = w_j^2 the hover is nearest to (the allocator's `preferred`). Empty: 0, i.e. the
  // minimum-norm hover. Pass per_module_hover()'s F to get that one back exactly.
  std::vector<double> preferred_F;
  // Bounds on F_j [rad^2/s^2]; empty: [w_min^2, w_max^2] of the rotor spec. Failed rotor: [0, 0].
  std::vector<double> lower_F, upper_F;
};

struct HoverPoint {
  Eigen::VectorXd speed_rad_s;  // w0_j, flat order
  // Wrench error of the full rotor model (friction included) at w0: (T - m g, Mx, My, Mz).
  Eigen::Vector4d residual = Eigen::Vector4d::Zero();
  bool feasible = false;  // the allocation met the hover wrench within the bounds
};

// Hover from the allocator: F = argmin |F - preferred| with B F = (m g, 0, 0, sum_j s_j k_F w_j).
// The friction torque k_F w is linear in w, so it is not in the effectiveness matrix; a few
// fixed-point passes on it make w0 an exact equilibrium of the full rotor model.
HoverPoint hover_point(const Rotorcraft& craft, const HoverOptions& options = {});

// Every module holding its own weight about its own com with the module's unique hover, the same
// four speeds in every module: the hover the fractal recursion (and the paper) assumes. It is a
// hover of the whole assembly because the module coms average to the assembly's com.
HoverPoint per_module_hover(const ModuleSpec& spec, int level);

// d(wrench)/dw at speeds w0: thrust 2 eta_j k_T w0_j a_j, moment (r_j - com) x (2 eta_j k_T w0_j a_j)
// - s_j (2 k_D w0_j + k_F) a_j. The gyroscopic torque -Omega x (s I_r w a) has no dw part at
// Omega = 0 and the spin-up torque none at steady speed.
WrenchJacobian hover_wrench_jacobian(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s);

// A at hover (level, psi = 0, all rates zero). Kinematics: d xi/dt = R V = V, d eta/dt = W(eta)
// Omega = Omega. Gravity in body axes, R^T (0, 0, -g): with z up (PHYSICS.md 1a) du/dt = +g theta
// and dv/dt = -g phi (the paper's z-down frame has the opposite signs). Drag is quadratic in the
// airspeed and the body rates, so its derivative at rest is zero; so are those of Omega x (m V)
// and Omega x (I Omega). The one rate term left is the rotors' net angular momentum
// h = sum_j s_j I_r w0_j a_j (zero when the spins balance): I dOmega/dt = h x Omega.
StateMatrix hover_state_matrix(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s);
// The same A without the rotors' angular momentum (h = 0): kinematics and gravity only. The
// wrench-input model uses it; it is exact for a hover whose spins balance.
StateMatrix rigid_hover_state_matrix();

// B from a wrench Jacobian: force rows / m into du, dv, dw; torque rows through I^-1 (full 3x3)
// into dp, dq, dr.
InputMatrix input_matrix(const WrenchJacobian& d, double mass_kg, const Eigen::Matrix3d& inertia_kgm2);

// The same model with the body wrench as input (dT along body z, dMx, dMy, dMz): B_w with
// B_rotor = B_w E when every rotor axis is body z (E = the thrust and torque rows of the Jacobian).
WrenchInputMatrix hover_wrench_input_matrix(double mass_kg, const Eigen::Matrix3d& inertia_kgm2);

struct HoverLinearization {
  HoverPoint hover;
  StateMatrix A = StateMatrix::Zero();
  InputMatrix B;
};

// A and B at the hover the options choose (hover_point).
HoverLinearization linearize_hover(const Rotorcraft& craft, const HoverOptions& options = {});
// A and B at given hover speeds (assumed to be a hover; no check).
HoverLinearization linearize_hover_at(const Rotorcraft& craft, const Eigen::VectorXd& w0_rad_s);

// The n-assembly's input model built from its module's by the generation rule (PHYSICS.md 4),
// at the per-module hover: the (k+1)-assembly's Jacobian is four copies of the k-assembly's, the
// thrust rows unchanged (thrust sensitivities add up to 4^n) and each copy's torque rows gaining
// d_i x force with d_i = 2^k r p_i (the moment arm doubles at every level); the mass is 4 m_k and
// the inertia 4 I_k + m_k |d_i|^2 (4 - 4/3) 1 (sum_i p_i p_i^T = 4/3 1).
struct RecursiveHoverModel {
  WrenchJacobian jacobian;  // about the assembly's com, flat rotor order
  double mass_kg = 0.0;
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();
  InputMatrix B;
};
RecursiveHoverModel recursive_hover_model(const ModuleSpec& spec, int level);

}  // namespace ftasim::assembly
