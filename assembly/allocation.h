// Control allocation: the effectiveness matrix of a rotor set and a bounded, prioritised least-squares allocator.
#pragma once

#include <algorithm>

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/rotor_set.h"

namespace ftasim::assembly {

// Wrench per unit control: column j is what F_j = w_j^2 [rad^2/s^2] of rotor j produces.
// Row 0: thrust along body +z [N]; rows 1..3: torque about body x, y, z through the com [N m].
using Effectiveness = Eigen::Matrix<double, 4, Eigen::Dynamic>;

// Column j from geometry: thrust t_j = eta_j k_T along the axis a_j, moment (r_j - com) x (t_j a_j)
// plus the reaction torque -s_j k_D a_j. The friction torque k_F w is linear in w, so it is not
// part of this matrix: a controller subtracts it from the desired yaw torque.
Effectiveness effectiveness_matrix(std::span<const Rotor> rotors, const Eigen::Vector3d& com_m,
                                   double k_thrust_N_per_rad2s2, double k_drag_Nm_per_rad2s2);

struct AllocatorOptions {
  // The first priority level minimises (roll_weight Mx_err)^2 + (pitch_weight My_err)^2; thrust
  // and yaw are one row each, so their levels need no weight.
  double roll_weight = 1.0;
  double pitch_weight = 1.0;
  // W_j in the distance to `preferred`, sum_j W_j (F_j - preferred_j)^2; empty means all 1.
  std::vector<double> rotor_weights;
  // Cap on iterations per call (predictor Newton steps and active-set iterations together); when
  // it runs out the result still lies within the bounds but may be suboptimal
  // (AllocationResult::converged). Seen at most ~150 on 16384 rotors in deep saturation.
  int max_iterations = 500;
  // When the first min-norm step leaves at least this many rotors outside their bounds, a Newton
  // predictor guesses the whole active set before the exact phase (1: always, a huge value: never).
  int predictor_min_violations = 3;
  // Start from the previous call's active set instead of from `preferred` alone. Pays when few
  // clamps change between calls (a controller's wrench changes little per step); when many do,
  // the predictor runs as from a cold start. The optimum is unique, so the answer is the same to
  // rounding, but its last bits then depend on the calls before: off by default (deterministic
  // for a given sequence of calls either way).
  bool warm_start = false;
};

struct AllocationResult {
  Eigen::Vector4d achieved = Eigen::Vector4d::Zero();  // B F: (T [N], Mx, My, Mz [N m])
  bool saturated = false;   // the desired wrench is not achievable within the bounds
  bool converged = true;    // false only when max_iterations ran out
  int iterations = 0;       // predictor Newton steps plus active-set iterations
};

// What one allocation works in, and what it leaves for the next (the warm start: the last
// iterate and active set, read only with AllocatorOptions::warm_start). Sized by
// Allocator::workspace() for one rotor set; one per thread that allocates at once.
struct AllocatorWorkspace {
  Eigen::VectorXd f;      // current iterate
  Eigen::VectorXd trial;  // candidate iterate
  std::vector<std::int8_t> status;
  std::vector<std::int8_t> trial_status;
  std::vector<std::uint8_t> tabu;        // 1: barred from release until the next step with progress
  std::vector<Eigen::Index> tabu_list;   // which entries of tabu are set
  bool has_previous = false;             // a call has left its iterate here
};

// Bounded lexicographic least squares, F = argmin over lower <= F <= upper of, in this order:
//   1. |(Mx, My) - desired| (weighted as in the options),
//   2. |T - desired|,
//   3. |Mz - desired|,
//   4. sum_j W_j (F_j - preferred_j)^2,
// each level minimised exactly over the minimisers of the levels before it. An achievable wrench
// is therefore met exactly (to rounding) by the F nearest to `preferred`. "Exactly" up to stated
// tolerances: rank decisions at 1e-11 of the Gram matrix's scale, and a level is not served by a
// direction that moves it by less than about 1e-4 of that direction's whole effect (in rows scaled to
// unit authority), so a rounding-size gain at one level never buys a large loss at the next.
// Built once per rotor set (the design: constant between two changes of the rotor set);
// allocate() does no heap allocation.
class Allocator {
 public:
  explicit Allocator(Effectiveness b, AllocatorOptions options = {});

  // All spans have rotor_count() entries; lower <= upper (a failed rotor has lower = upper = 0);
  // bounds may be infinite. `out` may be the same buffer as `preferred`. Works in `work` (from
  // workspace()): calls with different workspaces may run at once.
  AllocationResult allocate(const Eigen::Vector4d& wrench, std::span<const double> lower,
                            std::span<const double> upper, std::span<const double> preferred,
                            std::span<double> out, AllocatorWorkspace& work) const;
  // The same in the allocator's own workspace (one-off uses; not thread safe).
  AllocationResult allocate(const Eigen::Vector4d& wrench, std::span<const double> lower,
                            std::span<const double> upper, std::span<const double> preferred,
                            std::span<double> out);
  // A workspace sized for this rotor set, holding no previous call.
  AllocatorWorkspace workspace() const;

  const Effectiveness& effectiveness() const { return b_; }
  Eigen::Index rotor_count() const { return b_.cols(); }

 private:
  enum : std::int8_t { kFree = 0, kLower = 1, kUpper = 2, kFixed = 3 };
  struct Subproblem;
  struct Call;

  void start(Call& call) const;
  void subproblem_sums(const Call& call, Eigen::Matrix4d& gram, Eigen::Vector4d& target) const;
  Subproblem solve_subproblem(const Eigen::Matrix4d& gram, const Eigen::Vector4d& target,
                              Eigen::Index free_rotors) const;
  bool exact_phase(Call& call) const;
  void predict(Call& call, const Eigen::Vector4d& lambda0, Eigen::Index expected_free) const;
  struct DualCounts {
    Eigen::Index changed = 0;  // rotors whose status differs from the workspace's
    Eigen::Index free = 0;
  };
  DualCounts evaluate_dual(const Call& call, const Eigen::Vector4d& eps, const Eigen::Vector4d& lambda,
                           bool sum_free, Eigen::Matrix4d& gram, Eigen::Vector4d& gradient) const;
  bool newton_stage(Call& call, const Eigen::Vector4d& eps, int max_steps, bool& sum_free,
                    Eigen::Vector4d& lambda, Eigen::Matrix4d& gram, Eigen::Vector4d& gradient) const;
  Eigen::Index release_candidate(const Call& call, const Subproblem& sub, int& candidates) const;
  void clear_tabu(Call& call) const;

  Effectiveness b_;            // as given, physical units
  Effectiveness scaled_;       // D b: rows scaled so that B W^-1 B^T has a unit diagonal
  Eigen::Vector4d row_scale_;  // D
  Eigen::VectorXd weight_;     // W_j
  Eigen::VectorXd weight_inv_;
  Eigen::Matrix4d gram_all_;   // scaled_ W^-1 scaled_^T over all rotors
  int max_iterations_;
  int predictor_min_violations_;
  bool warm_start_;
  AllocatorWorkspace own_;  // the one-off allocate's
};

// Whether some lower <= F <= upper gives exactly (weight, 0, 0, 0): PHYSICS.md section 6. Decided
// by the allocator (exact lexicographic, so an achievable wrench is met to rounding): feasible when
// the allocation of hover is not saturated, i.e. every row is met to 1e-9 of the sum of the
// magnitudes of that row's contributions.
bool can_hover(const Effectiveness& b, double weight_N, std::span<const double> lower,
               std::span<const double> upper);

}  // namespace ftasim::assembly
