// The control margin from the zonotope's facet normals, exactly over every generator triple or as a certified interval from sub-assemblies and a facet search.
#include "assembly/control_margin.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "assembly/zonotope_normals.h"

namespace ftasim::assembly {

namespace {

// min(h(n) - n.G, h(-n) + n.G): both facets with unit normal +-n at once.
double facet_pair_value(const ZonotopeGenerators& z, const Eigen::Vector4d& n, const Eigen::Vector4d& G) {
  double plus = 0.0, minus = 0.0;
  for (std::size_t j = 0; j < z.size(); ++j) {
    const double d = n.dot(z.edge(j));
    (d > 0 ? plus : minus) += d;
  }
  const double at = n.dot(G);
  return std::min(plus - at, -minus + at);
}

struct ExactMargin {
  double value = std::numeric_limits<double>::infinity();
  Eigen::Vector4d normal = Eigen::Vector4d::Zero();
};

// Every triple's facet pair, for the hover wrench G (any point, not only (m g, 0, 0, 0)).
ExactMargin exact_margin(const ZonotopeGenerators& z, const Eigen::Vector4d& G) {
  ExactMargin best;
  for_each_facet_normal(z, [&](const Eigen::Vector4d& n) {
    const double v = facet_pair_value(z, n, G);
    if (v < best.value) best = {v, n};
  });
  if (!std::isfinite(best.value)) {
    // Fewer than three independent live rotors: Z spans at most a plane; its distance along any
    // normal of that plane is -|n.G| (or 0 with nothing live and G = 0).
    best.value = -G.norm();
  }
  return best;
}

// The least-squares hover over the live rotors, t = A^T (A A^T)^-1 b with A the four hover rows
// (with group_rotors > 0, each group's yaw row, held at zero, in place of the whole yaw row,
// their sum): thrust spread as evenly as the equalities allow, so that each group's share looks
// like a hover of its own. Feasible when it lies within the bounds.
HoverCentre least_norm_hover(const HoverProblem& p, std::span<const int> failed, int group_rotors) {
  const Eigen::Index n = p.rotor_count();
  std::vector<char> dead(static_cast<std::size_t>(n), 0);
  for (const int j : failed) dead[static_cast<std::size_t>(j)] = 1;
  const Eigen::Index groups = group_rotors > 0 ? (n + group_rotors - 1) / group_rotors : 0;
  const Eigen::Index whole_rows = groups > 0 ? 3 : 4;  // thrust, roll, pitch (and yaw without groups)
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(whole_rows + groups, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (dead[static_cast<std::size_t>(j)]) continue;
    A.block(0, j, whole_rows, 1) = p.per_thrust.block(0, j, whole_rows, 1);
    if (groups > 0) A(whole_rows + j / group_rotors, j) = p.per_thrust(3, j);
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(whole_rows + groups);
  b(0) = p.weight_N;
  const Eigen::MatrixXd AAt = A * A.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(AAt);
  HoverCentre out;
  if (ldlt.info() != Eigen::Success) return out;
  const Eigen::VectorXd t = A.transpose() * ldlt.solve(b);
  if (!((A * t - b).norm() <= 1e-9 * p.weight_N)) return out;  // dependent rows (a group with no live rotor)
  for (Eigen::Index j = 0; j < n; ++j)
    if (t(j) < 0.0 || t(j) > p.max_thrust_N[static_cast<std::size_t>(j)]) return out;
  out.feasible = true;
  out.thrust_N.assign(t.data(), t.data() + n);
  return out;
}

}  // namespace

double control_margin(const HoverProblem& p, std::span<const int> failed) {
  return exact_margin(zonotope_generators(p, failed), Eigen::Vector4d(p.weight_N, 0.0, 0.0, 0.0)).value;
}

MarginBounds control_margin_bounds(const HoverProblem& p, std::span<const int> failed, const MarginBudget& budget,
                                   const HoverReserves* reserves) {
  const ZonotopeGenerators z = zonotope_generators(p, failed);
  const Eigen::Vector4d G(p.weight_N, 0.0, 0.0, 0.0);
  MarginBounds out;
  out.upper = std::numeric_limits<double>::infinity();
  const auto consider = [&](const Eigen::Vector4d& n) {
    const double v = facet_pair_value(z, n, G);
    out.upper = std::min(out.upper, v);
    return v;
  };
  const int group = std::max(1, budget.group_rotors);
  // Upper first (the splits below stop once the lower bound meets it): the ray from G along
  // each axis leaves Z no nearer than Z's boundary is; then the facet search.
  if (reserves != nullptr)
    out.upper = std::min({reserves->thrust_up_N, reserves->thrust_down_N, reserves->roll_Nm, reserves->pitch_Nm, reserves->yaw_Nm});
  out.nodes += local_facet_search(z, budget.node_limit, consider, [] { return true; });
  // Lower, G inside Z: Z is the Minkowski sum of its sub-assemblies' zonotopes Z_g, and G the
  // sum of the G_g = sum over g of t_j c_j for a hover t; a ball of radius r_g about G_g inside
  // each Z_g sums to a ball of radius sum r_g about G inside Z. Each r_g is Z_g's exact margin
  // at G_g (zero where G_g is on Z_g's boundary). The splits, in order until one meets the
  // upper bound (to rounding), the largest sum kept: the least-squares hover with each group's
  // yaw torque zero (yaw is these assemblies' thin direction: a group that hovers with a yaw of
  // its own spends its yaw margin on it; on the healthy levels 4 and 5 this one closes the
  // interval), the plain least-squares hover, then the central hovers (LPs) with and without
  // the groups' yaw rows, for sets whose least-squares hover leaves the bounds.
  const Eigen::Index n = p.rotor_count();
  std::vector<double> radii;
  double residual = 0.0;
  const auto split_bound = [&](const HoverCentre& split) {
    double sum = 0.0;
    radii.clear();
    // The split's shares sum to G only to rounding (and the LP's tolerance): the balls are about
    // G + e, so they hold a ball about G of |e| less.
    Eigen::Vector4d total = -G;
    for (Eigen::Index j = 0; j < n; ++j) total += split.thrust_N[static_cast<std::size_t>(j)] * p.per_thrust.col(j);
    residual = total.norm();
    std::vector<int> dead_or_other;
    for (Eigen::Index first = 0; first < n; first += group) {
      const Eigen::Index last = std::min<Eigen::Index>(n, first + group);
      dead_or_other.assign(failed.begin(), failed.end());
      for (Eigen::Index j = 0; j < n; ++j)
        if (j < first || j >= last) dead_or_other.push_back(static_cast<int>(j));
      const ZonotopeGenerators zg = zonotope_generators(p, dead_or_other);
      Eigen::Vector4d Gg = Eigen::Vector4d::Zero();
      for (Eigen::Index j = first; j < last; ++j) Gg += split.thrust_N[static_cast<std::size_t>(j)] * p.per_thrust.col(j);
      const ExactMargin m = exact_margin(zg, Gg);
      sum += std::max(0.0, m.value);
      radii.push_back(std::max(0.0, m.value));
      const auto size = static_cast<std::int64_t>(zg.size());
      out.nodes += size * (size - 1) * (size - 2) / 6;
      // The group's tightest normal is a facet normal of Z too (three of its generators).
      if (m.normal.squaredNorm() > 0) consider(m.normal);
    }
    return sum - residual;
  };
  const auto closed = [&] { return out.lower >= out.upper - 1e-12 * std::abs(out.upper); };
  bool inside = false;
  const std::function<HoverCentre()> splits[] = {
      [&] { return least_norm_hover(p, failed, group); }, [&] { return least_norm_hover(p, failed, 0); },
      [&] { return central_hover(p, failed, group); }, [&] { return central_hover(p, failed); }};
  for (const auto& split : splits) {
    if (inside && closed()) break;
    const HoverCentre t = split();
    if (!t.feasible) continue;
    inside = true;
    const double sum = split_bound(t);
    if (sum > out.lower || out.split_thrust_N.empty()) {
      out.lower = sum;
      out.split_thrust_N = t.thrust_N;
      out.group_margins = radii;
      out.split_residual = residual;
    }
  }
  if (!inside) {
    // Outside: the smallest facet value is at least minus G's distance to Z, which is at most
    // |G - z| for the attainable z nearest G in the 1-norm.
    out.lower = -nearest_attainable_distance(p, failed);
  }
  // Rounding can put the sum a few ulps above the facet found; more than that is a broken bound.
  const double scale = std::max(1.0, std::abs(out.upper));
  if (out.lower > out.upper + 1e-9 * scale)
    throw std::logic_error("control_margin_bounds: the lower bound exceeds a facet's value");
  out.lower = std::min(out.lower, out.upper);
  return out;
}

}  // namespace ftasim::assembly
