// The attainable-wrench zonotope of a rotor set: its live generators, every facet normal, and a budgeted local search over facet normals.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/hover_feasibility.h"

namespace ftasim::assembly {

// Z = {sum_j t_j c_j : 0 <= t_j <= max_j} over the live rotors: direction c_j (the wrench per
// newton) and edge g_j = max_j c_j of each, stored column by column, with its flat rotor index.
struct ZonotopeGenerators {
  Eigen::Matrix<double, 4, Eigen::Dynamic> direction, edges;
  std::vector<int> rotor;
  std::size_t size() const { return rotor.size(); }
  Eigen::Vector4d edge(std::size_t j) const { return edges.col(static_cast<Eigen::Index>(j)); }
};

// The rotors not in `failed` with a positive maximum thrust.
ZonotopeGenerators zonotope_generators(const HoverProblem& p, std::span<const int> failed);

// The vector orthogonal to a, b and c in R^4 (the cofactors of the 3 x 4 matrix [a b c]^T):
// zero when they are dependent.
Eigen::Vector4d triple_normal(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c);

// Calls visit(n) with the unit normal of every triple i < j < k of generators of rank 3 (one
// sign; Z has a facet with normal n and one with -n): C(N, 3) calls.
void for_each_facet_normal(const ZonotopeGenerators& z, const std::function<void(const Eigen::Vector4d&)>& visit);

// A deterministic local search over facet normals for where the exact pass is out of reach:
// `score(n)` (smaller better, both signs of n are the caller's) is evaluated on seed triples
// (generators 4i, 4i + 1, 4i + 2: with no rotor failed, each module's first three rotors), then,
// from each seed in order of its score, a descent: to the best of its neighbours (one of the
// three generators swapped for one of the `width` generators nearest the facet's plane) while
// that improves, then on to the next seed. It stops after node_limit normals or when
// `keep_going` says so; returns the number of normals scored.
std::int64_t local_facet_search(const ZonotopeGenerators& z, std::int64_t node_limit,
                                const std::function<double(const Eigen::Vector4d&)>& score,
                                const std::function<bool()>& keep_going, int width = 24);

}  // namespace ftasim::assembly
