// The optimal assignment of slots to candidates (modules to the target's slots): the Hungarian method with row and column potentials.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ftasim::planning {

// Which candidate takes each slot: `candidate_of_slot[s]` for slot s (rows of the cost matrix),
// every candidate at most once; `total_cost` the sum of the chosen costs. Not feasible when some
// slot can be given no candidate without a forbidden (infinite) cost.
struct Assignment {
  bool feasible = false;
  std::vector<int> candidate_of_slot;
  double total_cost = 0.0;
};

// Minimises the total cost over one-to-one assignments of every slot (row) to a distinct
// candidate (column): slots <= candidates (spares stay unassigned). Costs are finite or +inf
// (forbidden); NaN or -inf is an error. Exact, O(slots^2 candidates), deterministic: among
// assignments of equal cost the one found is a function of the matrix alone (ties broken by
// the lower index).
Assignment optimal_assignment(const Eigen::MatrixXd& cost);

}  // namespace ftasim::planning
