// The Hungarian method for a rectangular cost matrix, written here rather than taken from a library: COIN-OR Clp solves the same LP (its vertices are integral) but returns whichever optimal vertex its pivoting meets, a plan must not change with a solver's internals, and this is exact in O(n^2 m) with no tolerance.
#include "planning/assignment.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ftasim::planning {

Assignment optimal_assignment(const Eigen::MatrixXd& cost) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  if (n > m) throw std::invalid_argument("optimal_assignment: more slots than candidates");
  // Forbidden entries as one large finite cost, larger than any assignment of allowed ones can
  // sum to, so that an optimum uses one only when no assignment avoids them all.
  double allowed_sum = 0.0;
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < m; ++c) {
      const double v = cost(r, c);
      if (std::isnan(v) || v == -std::numeric_limits<double>::infinity())
        throw std::invalid_argument("optimal_assignment: a cost is NaN or -inf");
      if (std::isfinite(v)) allowed_sum += std::abs(v);
    }
  const double forbidden = 2.0 * allowed_sum + 1.0;
  const auto at = [&](Eigen::Index r, Eigen::Index c) { return std::isfinite(cost(r, c)) ? cost(r, c) : forbidden; };
  // Potentials u (slots) and v (candidates), with index 0 a virtual candidate: slot_of[c] is the
  // slot (1-based) candidate c holds, 0 none. Each slot in turn is added by a shortest
  // augmenting path over reduced costs (Dijkstra on the dense graph).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0), v(static_cast<std::size_t>(m + 1), 0.0);
  std::vector<Eigen::Index> slot_of(static_cast<std::size_t>(m + 1), 0), way(static_cast<std::size_t>(m + 1), 0);
  std::vector<double> reach(static_cast<std::size_t>(m + 1));
  std::vector<char> used(static_cast<std::size_t>(m + 1));
  for (Eigen::Index slot = 1; slot <= n; ++slot) {
    slot_of[0] = slot;
    Eigen::Index c0 = 0;
    std::fill(reach.begin(), reach.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(c0)] = 1;
      const Eigen::Index r0 = slot_of[static_cast<std::size_t>(c0)];
      double delta = inf;
      Eigen::Index c1 = 0;
      for (Eigen::Index c = 1; c <= m; ++c) {
        if (used[static_cast<std::size_t>(c)]) continue;
        const double reduced = at(r0 - 1, c - 1) - u[static_cast<std::size_t>(r0)] - v[static_cast<std::size_t>(c)];
        if (reduced < reach[static_cast<std::size_t>(c)]) {
          reach[static_cast<std::size_t>(c)] = reduced;
          way[static_cast<std::size_t>(c)] = c0;
        }
        if (reach[static_cast<std::size_t>(c)] < delta) {  // strict: the lowest index among equals
          delta = reach[static_cast<std::size_t>(c)];
          c1 = c;
        }
      }
      for (Eigen::Index c = 0; c <= m; ++c) {
        if (used[static_cast<std::size_t>(c)]) {
          u[static_cast<std::size_t>(slot_of[static_cast<std::size_t>(c)])] += delta;
          v[static_cast<std::size_t>(c)] -= delta;
        } else {
          reach[static_cast<std::size_t>(c)] -= delta;
        }
      }
      c0 = c1;
    } while (slot_of[static_cast<std::size_t>(c0)] != 0);
    // Augment along the path back to the virtual candidate.
    do {
      const Eigen::Index c1 = way[static_cast<std::size_t>(c0)];
      slot_of[static_cast<std::size_t>(c0)] = slot_of[static_cast<std::size_t>(c1)];
      c0 = c1;
    } while (c0 != 0);
  }
  Assignment out;
  out.candidate_of_slot.assign(static_cast<std::size_t>(n), -1);
  for (Eigen::Index c = 1; c <= m; ++c)
    if (slot_of[static_cast<std::size_t>(c)] > 0)
      out.candidate_of_slot[static_cast<std::size_t>(slot_of[static_cast<std::size_t>(c)] - 1)] = static_cast<int>(c - 1);
  out.feasible = true;
  for (Eigen::Index r = 0; r < n; ++r) {
    const double c = cost(r, out.candidate_of_slot[static_cast<std::size_t>(r)]);
    out.feasible = out.feasible && std::isfinite(c);
    out.total_cost += c;
  }
  if (!out.feasible) out.total_cost = inf;
  return out;
}

}  // namespace ftasim::planning
