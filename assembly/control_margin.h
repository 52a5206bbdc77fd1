// The available control authority index (Du, Yang and Quan 2015) of a rotor set at hover: the signed distance from the hover wrench to the boundary of the attainable set, exactly from the zonotope's facets or as a certified interval.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "assembly/hover_feasibility.h"

namespace ftasim::assembly {

// The attainable set is the zonotope Z = {sum_j t_j c_j : 0 <= t_j <= max_j} (c_j and max_j of
// the HoverProblem, the failed rotors' max 0), in the coordinates (thrust N, roll, pitch, yaw
// N m). Its facets' normals are the unit normals n of the hyperplanes spanned by three
// generators of rank 3 (both signs), and Z's support along n is h(n) = sum_j max_j max(0, n.c_j).
// The margin is min over the facets of h(n) - n.G, G = (m g, 0, 0, 0): inside Z, the distance
// from G to Z's boundary (Du et al.'s index); outside, that same smallest value, negative: the
// worst facet violation, not a Euclidean distance. Exact: every triple of live rotors (C(n, 3):
// 2.7 million at 256 rotors); meant up to level 3.
double control_margin(const HoverProblem& p, std::span<const int> failed);

// Where C(n, 3) is out of reach: lower <= control_margin <= upper, from a fixed amount of work.
//  lower, G inside Z: Z is the Minkowski sum of the zonotopes of consecutive groups of
//    group_rotors rotors (sub-assemblies: 64 rotors are a 2-assembly); split G by a hover into
//    the groups' shares G_g (the least-squares hover with each group's yaw held at zero, the
//    plain least-squares one, then central hovers from LPs, until the bounds meet), each G_g
//    has its group's exact margin r_g >= 0, and the sum of r_g less the split's residual
//    |sum G_g - G| is a radius about G inside Z.
//  lower, G outside Z: minus |G - z|, z the attainable wrench nearest G in the 1-norm (an LP).
//  upper: the smallest facet value found: the groups' tightest facet normals (facets of Z as
//    well), then a local search over facet normals of node_limit normals (zonotope_normals.h);
//    with the reserves given (the set's, which it has only when it can hover), also the
//    smallest per-axis reserve (the ray from G along an axis leaves Z no nearer than Z's
//    boundary is).
struct MarginBudget {
  int group_rotors = 64;
  std::int64_t node_limit = 20'000;
};
struct MarginBounds {
  double lower = 0.0, upper = 0.0;
  std::int64_t nodes = 0;  // facet normals evaluated
  // G inside Z: the split that gave `lower` (a hover, t_j per rotor), each group's r_g, and
  // |sum of the shares - G| (N and N m, to rounding).
  std::vector<double> split_thrust_N, group_margins;
  double split_residual = 0.0;
};
MarginBounds control_margin_bounds(const HoverProblem& p, std::span<const int> failed, const MarginBudget& budget = {},
                                   const HoverReserves* reserves = nullptr);

}  // namespace ftasim::assembly
