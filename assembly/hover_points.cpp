// Two more LPs over the hover problem on COIN-OR Clp: the central hover and the attainable wrench nearest the hover wrench.
#include <cmath>
#include <stdexcept>

#include "assembly/column_lp.h"
#include "assembly/hover_feasibility.h"

namespace ftasim::assembly {

using detail::ColumnLp;
using detail::live_upper;


HoverCentre central_hover(const HoverProblem& p, std::span<const int> failed, int yaw_free_group_rotors) {
  const int n = static_cast<int>(p.rotor_count());
  const std::vector<double> upper = live_upper(p, failed);
  ColumnLp lp;
  lp.add_row(p.weight_N, p.weight_N);
  for (int r = 1; r < 4; ++r) lp.add_row(0.0, 0.0);
  // Optionally each group's yaw row zero as well (rows 4, 5, ...).
  const int groups = yaw_free_group_rotors > 0 ? (n + yaw_free_group_rotors - 1) / yaw_free_group_rotors : 0;
  for (int g = 0; g < groups; ++g) lp.add_row(0.0, 0.0);
  // Per live rotor two rows: t_j - s >= 0 and t_j + s <= max_j.
  std::vector<int> first_row(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j) {
    if (!(upper[static_cast<std::size_t>(j)] > 0.0)) continue;
    first_row[static_cast<std::size_t>(j)] = lp.rows;
    lp.add_row(0.0, COIN_DBL_MAX);
    lp.add_row(-COIN_DBL_MAX, upper[static_cast<std::size_t>(j)]);
  }
  std::vector<std::pair<int, double>> s_entries;
  for (int j = 0; j < n; ++j) {
    std::vector<std::pair<int, double>> e;
    for (int r = 0; r < 4; ++r) e.emplace_back(r, p.per_thrust(r, j));
    if (groups > 0) e.emplace_back(4 + j / yaw_free_group_rotors, p.per_thrust(3, j));
    const int f = first_row[static_cast<std::size_t>(j)];
    if (f >= 0) {
      e.emplace_back(f, 1.0);
      e.emplace_back(f + 1, 1.0);
      s_entries.emplace_back(f, -1.0);
      s_entries.emplace_back(f + 1, 1.0);
    }
    lp.add_column(e, 0.0, upper[static_cast<std::size_t>(j)], 0.0);
  }
  lp.add_column(s_entries, 0.0, COIN_DBL_MAX, -1.0);  // maximise s
  const std::vector<double> x = lp.solve();
  HoverCentre out;
  if (x.empty()) return out;
  out.feasible = true;
  out.thrust_N.assign(x.begin(), x.begin() + n);
  out.slack_N = x[static_cast<std::size_t>(n)];
  return out;
}

double nearest_attainable_distance(const HoverProblem& p, std::span<const int> failed) {
  const int n = static_cast<int>(p.rotor_count());
  const std::vector<double> upper = live_upper(p, failed);
  ColumnLp lp;
  lp.add_row(p.weight_N, p.weight_N);
  for (int r = 1; r < 4; ++r) lp.add_row(0.0, 0.0);
  for (int j = 0; j < n; ++j) {
    std::vector<std::pair<int, double>> e;
    for (int r = 0; r < 4; ++r) e.emplace_back(r, p.per_thrust(r, j));
    lp.add_column(e, 0.0, upper[static_cast<std::size_t>(j)], 0.0);
  }
  // Each row's excess either way, at cost 1: the 1-norm of G - z.
  for (int r = 0; r < 4; ++r) {
    lp.add_column({{r, 1.0}}, 0.0, COIN_DBL_MAX, 1.0);
    lp.add_column({{r, -1.0}}, 0.0, COIN_DBL_MAX, 1.0);
  }
  const std::vector<double> x = lp.solve();
  if (x.empty()) throw std::logic_error("nearest_attainable_distance: the LP, always feasible, was not solved");
  // The 2-norm of the residual G - z as it stands, recomputed from the thrusts.
  Eigen::Vector4d z = Eigen::Vector4d::Zero();
  for (int j = 0; j < n; ++j) z += x[static_cast<std::size_t>(j)] * p.per_thrust.col(j);
  return (Eigen::Vector4d(p.weight_N, 0, 0, 0) - z).norm();
}

}  // namespace ftasim::assembly
