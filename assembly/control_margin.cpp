// The control margin from the zonotope's facet normals: generalised cross products of generator triples.
#include "assembly/control_margin.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace ftasim::assembly {

namespace {
// The vector orthogonal to a, b and c in R^4 (the cofactors of the 3 x 4 matrix [a b c]^T): zero
// when they are dependent.
Eigen::Vector4d normal_of(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c) {
  const auto det3 = [&](int i, int j, int k) {
    return a(i) * (b(j) * c(k) - b(k) * c(j)) - a(j) * (b(i) * c(k) - b(k) * c(i)) + a(k) * (b(i) * c(j) - b(j) * c(i));
  };
  return Eigen::Vector4d(det3(1, 2, 3), -det3(0, 2, 3), det3(0, 1, 3), -det3(0, 1, 2));
}
}  // namespace

double control_margin(const HoverProblem& p, std::span<const int> failed) {
  const Eigen::Index n = p.rotor_count();
  std::vector<char> dead(static_cast<std::size_t>(n), 0);
  for (const int j : failed) {
    if (j < 0 || j >= n) throw std::invalid_argument("control_margin: a failed rotor index outside the rotor set");
    dead[static_cast<std::size_t>(j)] = 1;
  }
  // The live generators, as columns: c_j (directions) and g_j = max_j c_j (the edges of Z).
  std::vector<Eigen::Vector4d> c, g;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double hi = p.max_thrust_N[static_cast<std::size_t>(j)];
    if (dead[static_cast<std::size_t>(j)] || !(hi > 0.0)) continue;
    c.push_back(p.per_thrust.col(j));
    g.push_back(hi * p.per_thrust.col(j));
  }
  const Eigen::Vector4d G(p.weight_N, 0.0, 0.0, 0.0);
  const std::size_t m = c.size();
  // Which triples are dependent: relative to the product of their lengths.
  double scale = 0.0;
  for (const auto& v : c) scale = std::max(scale, v.norm());
  const double tiny = 1e-12 * scale * scale * scale;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        Eigen::Vector4d normal = normal_of(c[i], c[j], c[k]);
        const double length = normal.norm();
        if (!(length > tiny)) continue;
        normal /= length;
        // Both facets with this normal at once: h(n) - n.G and h(-n) + n.G.
        double plus = 0.0, minus = 0.0;
        for (const Eigen::Vector4d& e : g) {
          const double d = normal.dot(e);
          (d > 0 ? plus : minus) += d;
        }
        const double at = normal.dot(G);
        best = std::min({best, plus - at, -minus + at});
      }
  if (!std::isfinite(best)) {
    // Fewer than three independent live rotors: Z spans at most a plane; its distance along any
    // normal of that plane is -|n.G| (or 0 with nothing live and G = 0).
    best = -G.norm();
  }
  return best;
}

}  // namespace ftasim::assembly
