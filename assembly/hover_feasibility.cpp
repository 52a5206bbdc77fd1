// The hover LP on COIN-OR Clp: four equality rows over the rotor thrusts.
#include "assembly/hover_feasibility.h"

#include "assembly/assembly_mass.h"
#include "assembly/column_lp.h"
#include "assembly/gravity.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>

namespace ftasim::assembly {

HoverProblem hover_problem(std::span<const Rotor> rotors, const Eigen::Vector3d& com_m, const RotorSpec& rotor,
                           double weight_N, double identical_max_thrust_N) {
  HoverProblem p;
  p.weight_N = weight_N;
  const Effectiveness b = effectiveness_matrix(rotors, com_m, rotor.k_thrust_N_per_rad2s2, rotor.k_drag_Nm_per_rad2s2);
  p.per_thrust.resize(4, b.cols());
  p.max_thrust_N.resize(static_cast<std::size_t>(b.cols()));
  const double w_max2 = rotor.speed_max_rad_s * rotor.speed_max_rad_s;
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    const double eta = rotors[static_cast<std::size_t>(j)].efficiency;
    p.per_thrust.col(j) = b.col(j) / (eta * rotor.k_thrust_N_per_rad2s2);
    p.max_thrust_N[static_cast<std::size_t>(j)] = eta * rotor.k_thrust_N_per_rad2s2 * w_max2;
    if (identical_max_thrust_N > 0.0) {
      // The paper's rotors: the same thrust range and reaction ratio whatever the frame losses.
      const Rotor& r = rotors[static_cast<std::size_t>(j)];
      p.per_thrust(3, j) = (r.pos_m - com_m).cross(r.axis).z() - r.spin * rotor.k_drag_Nm_per_rad2s2 / rotor.k_thrust_N_per_rad2s2 * r.axis.z();
      p.max_thrust_N[static_cast<std::size_t>(j)] = identical_max_thrust_N;
    }
  }
  return p;
}

HoverProblem fault_analysis_problem(ModuleSpec spec, int level, double mass_kg, double identical_max_thrust_N) {
  spec.rotor.speed_min_rad_s = 0.0;
  const AssemblyMass mass = assembly_mass(spec, level);
  return hover_problem(assembly_rotors(spec, level), mass.total.com_m, spec.rotor,
                       (mass_kg > 0.0 ? mass_kg : mass.total.mass_kg) * kGravity_m_s2, identical_max_thrust_N);
}

namespace {

// The hover LP with row `free_row` (-1: none) unconstrained and `sense` times it minimised
// (sense 0: no objective). Returns Clp's status (0 optimal) and, optimal, the point and the row.
struct LpResult {
  bool optimal = false;
  std::vector<double> thrust_N;
  double free_row_value = 0;
};

LpResult solve(const HoverProblem& p, std::span<const int> failed, int free_row, double sense) {
  const int n = static_cast<int>(p.rotor_count());
  const std::vector<double> upper = detail::live_upper(p, failed);
  // Rows: thrust, roll, pitch, yaw; each an equality to the hover wrench but the free one.
  detail::ColumnLp lp;
  for (int r = 0; r < 4; ++r) {
    const double g = r == 0 ? p.weight_N : 0.0;
    if (r == free_row) lp.add_row(-COIN_DBL_MAX, COIN_DBL_MAX); else lp.add_row(g, g);
  }
  for (int j = 0; j < n; ++j) {
    lp.add_column({{0, p.per_thrust(0, j)}, {1, p.per_thrust(1, j)}, {2, p.per_thrust(2, j)}, {3, p.per_thrust(3, j)}}, 0.0,
                  upper[static_cast<std::size_t>(j)], free_row >= 0 ? sense * p.per_thrust(free_row, j) : 0.0);
  }
  LpResult out;
  const std::vector<double> x = lp.solve();
  out.optimal = !x.empty();
  if (out.optimal) {
    out.thrust_N = x;
    for (int j = 0; free_row >= 0 && j < n; ++j) out.free_row_value += p.per_thrust(free_row, j) * x[static_cast<std::size_t>(j)];
  }
  return out;
}

}  // namespace

HoverFeasibility hover_feasibility(const HoverProblem& p, std::span<const int> failed) {
  LpResult r = solve(p, failed, -1, 0.0);
  HoverFeasibility out;
  out.feasible = r.optimal;
  if (out.feasible) out.thrust_N = std::move(r.thrust_N);
  return out;
}

HoverReserves hover_reserves(const HoverProblem& p, std::span<const int> failed, const HoverFeasibility& hover) {
  HoverReserves out;
  if (!hover.feasible) return out;
  const auto extreme = [&](int row, double sense) { return solve(p, failed, row, sense).free_row_value; };
  out.thrust_up_N = std::max(0.0, extreme(0, -1.0) - p.weight_N);
  out.thrust_down_N = std::max(0.0, p.weight_N - extreme(0, 1.0));
  double* torque[3] = {&out.roll_Nm, &out.pitch_Nm, &out.yaw_Nm};
  for (int row = 1; row < 4; ++row) *torque[row - 1] = std::max(0.0, std::min(extreme(row, -1.0), -extreme(row, 1.0)));
  return out;
}

}  // namespace ftasim::assembly
