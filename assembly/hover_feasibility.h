// Hover feasibility of a rotor set with failed rotors: the linear program of PHYSICS.md section 6 over rotor thrusts, solved by COIN-OR Clp.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/allocation.h"
#include "assembly/module_spec.h"
#include "assembly/rotor_set.h"

namespace ftasim::assembly {

// Hover of a rigid rotor set, in rotor thrusts t_j (N): find 0 <= t_j <= max_thrust_N_j with
// sum_j t_j c_j = (m g, 0, 0, 0), c_j the wrench of rotor j per newton of its thrust (thrust
// along body z, roll, pitch, yaw torque about the centre of mass; for a rotor along +z at
// (x_j, y_j) from the com, (1, y_j, -x_j, -s_j k_D / (eta_j k_T))). A failed rotor's bound is 0.
// PHYSICS.md's fault model: no lower speed bound (w_min = 0, section 1b) and no bearing friction.
struct HoverProblem {
  Eigen::Matrix<double, 4, Eigen::Dynamic> per_thrust;  // c_j, column j
  std::vector<double> max_thrust_N;                     // per rotor, with no failure
  double weight_N = 0.0;
  Eigen::Index rotor_count() const { return per_thrust.cols(); }
};

// From the effectiveness matrix (column j per F_j = w_j^2: eta_j k_T w_j^2 of thrust) and the
// rotors' speed limit: c_j = b_j / (eta_j k_T), max thrust eta_j k_T w_max^2. With
// identical_max_thrust_N > 0 the rotors are the paper's identical ones instead: bounds [0, T]
// and one reaction ratio k_D / k_T for all (eta_j = 1 in the yaw row too).
HoverProblem hover_problem(std::span<const Rotor> rotors, const Eigen::Vector3d& com_m, const RotorSpec& rotor,
                           double weight_N, double identical_max_thrust_N = 0.0);

// The fault analysis's problem for an n-assembly of `spec`'s modules, as PHYSICS.md section 6
// poses it: no lower speed bound (w_min = 0, section 1b), the assembly's own mass unless mass_kg
// > 0, frame-loss bounds unless identical_max_thrust_N > 0 (as in hover_problem).
HoverProblem fault_analysis_problem(ModuleSpec spec, int level, double mass_kg = 0.0, double identical_max_thrust_N = 0.0);

struct HoverFeasibility {
  bool feasible = false;
  std::vector<double> thrust_N;  // a hover allocation when feasible (the LP's vertex), else empty
};

// The LP with the rotors of `failed` (indices, any order, repeats allowed) bounded to 0. Clp's
// initialSolve from a zero objective, single-threaded: the same answer for the same input.
// Independent of the flight allocator (assembly/allocation.h), which decides the same question
// through its lexicographic least squares (can_hover; a test compares the two).
HoverFeasibility hover_feasibility(const HoverProblem& p, std::span<const int> failed);

// What the rotors can add to the hover wrench along each axis while the other three stay at
// hover (PHYSICS.md section 6): the largest thrust above and below the weight (N), and the
// largest roll, pitch and yaw torque (N m) each the smaller of its two directions. Eight LPs
// over the same constraints with one row freed and maximised or minimised. All zero when the
// set cannot hover: `hover` is hover_feasibility(p, failed), which the caller has already.
struct HoverReserves {
  double thrust_up_N = 0, thrust_down_N = 0, roll_Nm = 0, pitch_Nm = 0, yaw_Nm = 0;
};
HoverReserves hover_reserves(const HoverProblem& p, std::span<const int> failed, const HoverFeasibility& hover);

// The central hover: the allocation whose smallest distance to a bound, min over the live rotors
// of min(t_j, max_j - t_j), is largest (an LP over t and that distance). Not feasible when the
// set cannot hover. With yaw_free_group_rotors > 0, also each group of that many consecutive
// rotors makes no yaw torque of its own (a sub-assembly's share of the hover without yaw).
struct HoverCentre {
  bool feasible = false;
  std::vector<double> thrust_N;
  double slack_N = 0.0;
};
HoverCentre central_hover(const HoverProblem& p, std::span<const int> failed, int yaw_free_group_rotors = 0);

// |G - z| (2-norm, thrust N and torque N m together) for the attainable wrench z nearest the
// hover wrench G in the 1-norm (an LP): at least G's distance to the attainable set; 0 when the
// set can hover.
double nearest_attainable_distance(const HoverProblem& p, std::span<const int> failed);

}  // namespace ftasim::assembly
