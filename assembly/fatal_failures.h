// The smallest rotor-failure sets that make hover impossible: exact from the zonotope's facet normals, by exhaustive subset search with symmetry, and certified bounds where neither reaches.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "assembly/hover_feasibility.h"

namespace ftasim::assembly {

// The rotor permutations that map the hover problem onto itself: sigma with c_sigma(j) = M c_j
// and max_sigma(j) = max_j for one M = diag(1, R, s), R a rotation or reflection of the
// horizontal torque plane (by a multiple of 30 deg) and s = +-1 on yaw; M fixes the hover
// wrench, so a failure set F is fatal exactly when sigma(F) is. The identity first.
std::vector<std::vector<int>> hover_symmetries(const HoverProblem& p);

struct FatalSearch {
  int lower_bound = 0;              // every failure set smaller than this keeps hover feasible (proved)
  int upper_bound = 0;              // = example_fatal_set.size()
  std::vector<int> example_fatal_set;  // flat indices, ascending; the hover LP finds it infeasible
  bool proven = false;              // lower_bound == upper_bound
  bool time_limited = false;        // the time cap, not the node budget, ended the search
  std::string lower_bound_by;       // "exhaustive", "facets", "directions", "sub-assemblies" or "hover LP"
  std::int64_t nodes = 0;  // failure sets checked (exhaustive), facet normals of the pass, or normals and cells beyond
  // The healthy set's control margin, from the same work: exact (both equal) after the facet
  // pass, control_margin_bounds' interval beyond it; NaN from the exhaustive search.
  double healthy_margin_lower = std::numeric_limits<double>::quiet_NaN();
  double healthy_margin_upper = std::numeric_limits<double>::quiet_NaN();
};

struct FatalBudget {
  // Where the exact pass is out of reach: facet normals the local search scores (a quarter) and
  // direction cells the branch and bound evaluates (the rest), in all.
  std::int64_t node_limit = 200'000;
  double time_limit_s = 0.0;          // 0: none; otherwise a cap that makes the answer machine-dependent
};

// Exhaustive: every failure set of size 1, 2, ... in increasing size, one per orbit of
// `symmetries`, until one is infeasible by the hover LP (or max_size is passed: then
// upper_bound is 0 and example_fatal_set empty). Meant for a few tens of rotors.
FatalSearch exhaustive_min_fatal(const HoverProblem& p, std::span<const std::vector<int>> symmetries, int max_size);

// Exact from the facets: F is fatal exactly when some facet of the live rotors' zonotope
// separates G, and every facet normal n is orthogonal to three live generators; for a given n
// the fewest failures that put G outside {z : n.z <= h(n)} are the rotors with the largest
// contributions max_j max(0, n.c_j), taken greedily. So the minimum over all C(N, 3) triples'
// normals (both signs) of that greedy count is the minimum fatal set size: every triple's
// normal visited (2.7 million at 256 rotors, a few seconds), no search tree. Beyond
// `exact_rotor_limit` rotors: an upper bound from a local search over normals and the branch
// and bound over directions (direction_search_min_fatal), node_limit between them, and lower
// bounds from that branch and bound and from sub-assemblies, the larger reported.
FatalSearch min_fatal_failures(const HoverProblem& p, const FatalBudget& budget = {}, int exact_rotor_limit = 256);

// The third path, on its own: branch and bound over the sphere of directions (each cell's bound
// on the greedy count from the range of every n.c_j over it; fatal_failures.cpp), node_limit
// cells, with the best fatal set seen at the cells' centres. min_fatal_failures uses it beyond
// the exact pass; alone it checks the other two where they reach.
FatalSearch direction_search_min_fatal(const HoverProblem& p, std::int64_t node_limit);

}  // namespace ftasim::assembly
