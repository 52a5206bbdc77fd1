// The zonotope's generators, the exhaustive facet-normal enumeration and the budgeted local search over facet normals.
#include "assembly/zonotope_normals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>

namespace ftasim::assembly {

ZonotopeGenerators zonotope_generators(const HoverProblem& p, std::span<const int> failed) {
  const Eigen::Index n = p.rotor_count();
  std::vector<char> dead(static_cast<std::size_t>(n), 0);
  for (const int j : failed) {
    if (j < 0 || j >= n) throw std::invalid_argument("zonotope_generators: a failed rotor index outside the rotor set");
    dead[static_cast<std::size_t>(j)] = 1;
  }
  ZonotopeGenerators z;
  for (Eigen::Index j = 0; j < n; ++j)
    if (!dead[static_cast<std::size_t>(j)] && p.max_thrust_N[static_cast<std::size_t>(j)] > 0.0) z.rotor.push_back(static_cast<int>(j));
  const auto m = static_cast<Eigen::Index>(z.rotor.size());
  z.direction.resize(4, m);
  z.edges.resize(4, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int j = z.rotor[static_cast<std::size_t>(i)];
    z.direction.col(i) = p.per_thrust.col(j);
    z.edges.col(i) = p.max_thrust_N[static_cast<std::size_t>(j)] * p.per_thrust.col(j);
  }
  return z;
}

Eigen::Vector4d triple_normal(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c) {
  const auto det3 = [&](int i, int j, int k) {
    return a(i) * (b(j) * c(k) - b(k) * c(j)) - a(j) * (b(i) * c(k) - b(k) * c(i)) + a(k) * (b(i) * c(j) - b(j) * c(i));
  };
  return Eigen::Vector4d(det3(1, 2, 3), -det3(0, 2, 3), det3(0, 1, 3), -det3(0, 1, 2));
}

namespace {

// Which triples are dependent: relative to the cube of the longest direction.
double dependence_tolerance(const ZonotopeGenerators& z) {
  double scale = 0.0;
  for (Eigen::Index j = 0; j < z.direction.cols(); ++j) scale = std::max(scale, z.direction.col(j).norm());
  return 1e-12 * scale * scale * scale;
}

}  // namespace

void for_each_facet_normal(const ZonotopeGenerators& z, const std::function<void(const Eigen::Vector4d&)>& visit) {
  const std::size_t m = z.size();
  const double tiny = dependence_tolerance(z);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        Eigen::Vector4d n = triple_normal(z.direction.col(static_cast<Eigen::Index>(i)), z.direction.col(static_cast<Eigen::Index>(j)),
                                          z.direction.col(static_cast<Eigen::Index>(k)));
        const double length = n.norm();
        if (!(length > tiny)) continue;
        visit(n / length);
      }
}

std::int64_t local_facet_search(const ZonotopeGenerators& z, std::int64_t node_limit,
                                const std::function<double(const Eigen::Vector4d&)>& score,
                                const std::function<bool()>& keep_going, int width) {
  using Triple = std::array<int, 3>;
  const int m = static_cast<int>(z.size());
  if (m < 3) return 0;
  const double tiny = dependence_tolerance(z);
  std::set<Triple> seen;
  std::int64_t nodes = 0;
  // Scores a triple once; +inf for a dependent one or past the budget.
  const auto evaluate = [&](Triple t, Eigen::Vector4d& normal) {
    std::sort(t.begin(), t.end());
    if (t[0] == t[1] || t[1] == t[2] || !seen.insert(t).second) return std::numeric_limits<double>::infinity();
    Eigen::Vector4d n = triple_normal(z.direction.col(t[0]), z.direction.col(t[1]), z.direction.col(t[2]));
    const double length = n.norm();
    if (!(length > tiny) || nodes >= node_limit || !keep_going()) return std::numeric_limits<double>::infinity();
    ++nodes;
    normal = n / length;
    return score(normal);
  };
  // Seeds: three generators of each module in turn (consecutive generators).
  struct Scored {
    double value;
    Triple triple;
    Eigen::Vector4d normal;
  };
  std::vector<Scored> seeds;
  for (int j = 0; j + 2 < m; j += 4) {
    const Triple t{j, j + 1, j + 2};
    Eigen::Vector4d n;
    const double v = evaluate(t, n);
    if (std::isfinite(v)) seeds.push_back({v, t, n});
  }
  std::stable_sort(seeds.begin(), seeds.end(), [](const Scored& a, const Scored& b) { return a.value < b.value; });
  // Descent from each seed in order of merit while the budget lasts: move to the best
  // neighbour while it improves.
  std::vector<std::pair<double, int>> near;
  for (const Scored& seed : seeds) {
    Scored at = seed;
    for (;;) {
      if (nodes >= node_limit || !keep_going()) return nodes;
      near.clear();
      for (int r = 0; r < m; ++r) {
        if (r == at.triple[0] || r == at.triple[1] || r == at.triple[2]) continue;
        const Eigen::Vector4d c = z.direction.col(r);
        near.emplace_back(std::abs(at.normal.dot(c)) / c.norm(), r);
      }
      const auto w = std::min<std::size_t>(static_cast<std::size_t>(width), near.size());
      std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(w), near.end());
      Scored step = at;
      for (std::size_t q = 0; q < w; ++q)
        for (int slot = 0; slot < 3; ++slot) {
          Triple t = at.triple;
          t[static_cast<std::size_t>(slot)] = near[q].second;
          Eigen::Vector4d n;
          const double v = evaluate(t, n);
          if (v < step.value) step = {v, t, n};
        }
      if (!(step.value < at.value)) break;
      at = step;
    }
  }
  return nodes;
}

}  // namespace ftasim::assembly
