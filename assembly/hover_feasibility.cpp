// The hover LP on COIN-OR Clp: four equality rows over the rotor thrusts.
#include "assembly/hover_feasibility.h"

#include "assembly/assembly_mass.h"
#include "assembly/gravity.h"

#include <Eigen/Geometry>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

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
  std::vector<double> lower(static_cast<std::size_t>(n), 0.0), upper(p.max_thrust_N), objective(static_cast<std::size_t>(n), 0.0);
  for (const int j : failed) {
    if (j < 0 || j >= n) throw std::invalid_argument("hover_feasibility: a failed rotor index outside the rotor set");
    upper[static_cast<std::size_t>(j)] = 0.0;
  }
  // Rows: thrust, roll, pitch, yaw; each an equality to the hover wrench but the free one. The
  // matrix column by column in one go (appending columns one at a time grew it quadratically:
  // 0.1 s for 4096 rotors).
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> rows;
  std::vector<double> values;
  for (int j = 0; j < n; ++j) {
    for (int r = 0; r < 4; ++r) {
      const double v = p.per_thrust(r, j);
      if (r == free_row) objective[static_cast<std::size_t>(j)] = sense * v;
      if (v == 0.0) continue;
      rows.push_back(r);
      values.push_back(v);
    }
    starts.push_back(static_cast<CoinBigIndex>(rows.size()));
  }
  std::vector<int> lengths(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) lengths[static_cast<std::size_t>(j)] = static_cast<int>(starts[static_cast<std::size_t>(j) + 1] - starts[static_cast<std::size_t>(j)]);
  const CoinPackedMatrix matrix(true, 4, n, static_cast<CoinBigIndex>(values.size()), values.data(), rows.data(), starts.data(),
                                lengths.data());
  double row_lower[4] = {p.weight_N, 0.0, 0.0, 0.0}, row_upper[4] = {p.weight_N, 0.0, 0.0, 0.0};
  if (free_row >= 0) {
    row_lower[free_row] = -COIN_DBL_MAX;
    row_upper[free_row] = COIN_DBL_MAX;
  }
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(matrix, lower.data(), upper.data(), objective.data(), row_lower, row_upper);
  // Row scales differ (newtons against newton metres of a few centimetres' arm): Clp's own
  // geometric scaling, and its default primal tolerance of 1e-7 on the scaled rows.
  model.scaling(2);
  // initialSolve: presolve and the method Clp picks. primal() alone, from the slack basis,
  // stopped with status 0 short of the optimum on these maximisations (the closed-form test of
  // the reserves found it), so it is not used.
  model.initialSolve();
  LpResult out;
  out.optimal = model.status() == 0 && model.primalFeasible();
  if (out.optimal) {
    const double* x = model.primalColumnSolution();
    out.thrust_N.assign(x, x + n);
    for (int j = 0; free_row >= 0 && j < n; ++j) out.free_row_value += p.per_thrust(free_row, j) * x[j];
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
