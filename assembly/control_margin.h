// The available control authority index (Du, Yang and Quan 2015) of a rotor set at hover: the signed distance from the hover wrench to the boundary of the attainable set, exactly from the zonotope's facets.
#pragma once

#include <span>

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

}  // namespace ftasim::assembly
