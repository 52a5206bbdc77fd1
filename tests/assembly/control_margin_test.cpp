// Tests of assembly/control_margin: the parallelotope's closed form, the sign against the hover LP, and every direction's support above the margin.
#include "assembly/control_margin.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "assembly/module_spec.h"

namespace ftasim::assembly {
namespace {

HoverProblem problem_of_level(int level) { return fault_analysis_problem(ModuleSpec{}, level); }

// Four rotors make a parallelotope {C t : 0 <= t <= max}: its facets are t_j = 0 and t_j = max_j,
// and G's distance to the hyperplane (C^-1 x)_j = const is |(C^-1 G)_j - const| / |row j of C^-1|.
TEST(ControlMargin, ALoneTetracopterMatchesTheParallelotopeClosedForm) {
  const HoverProblem p = problem_of_level(0);
  const Eigen::Matrix4d C = p.per_thrust;
  const Eigen::Matrix4d inv = C.inverse();
  const Eigen::Vector4d t = inv * Eigen::Vector4d(p.weight_N, 0, 0, 0);
  double expected = 1e300;
  for (int j = 0; j < 4; ++j) {
    const double row = inv.row(j).norm();
    expected = std::min({expected, t(j) / row, (p.max_thrust_N[static_cast<std::size_t>(j)] - t(j)) / row});
  }
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(control_margin(p, {}), expected, 1e-12 * p.weight_N);
  // With a rotor failed the set is flat (three generators): G lies off it, the margin negative.
  for (int k = 0; k < 4; ++k) EXPECT_LT(control_margin(p, std::vector<int>{k}), 0.0) << k;
}

// The margin is the minimum over all directions u of h(u) - u.G; every direction's value is at
// least the margin, and the margin's sign is the LP's feasibility.
TEST(ControlMargin, SignMatchesTheHoverLpAndNoDirectionBeatsIt) {
  const HoverProblem p = problem_of_level(1);
  const auto n = static_cast<int>(p.rotor_count());
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  int positive = 0, negative = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int k = static_cast<int>(rng() % 10);
    std::vector<int> ids(static_cast<std::size_t>(n));
    std::iota(ids.begin(), ids.end(), 0);
    std::shuffle(ids.begin(), ids.end(), rng);
    const std::vector<int> failed(ids.begin(), ids.begin() + k);
    const double margin = control_margin(p, failed);
    const bool feasible = hover_feasibility(p, failed).feasible;
    if (std::abs(margin) > 1e-9 * p.weight_N) {
      EXPECT_EQ(margin > 0, feasible) << k << " failed, margin " << margin;
    }
    (margin > 0 ? positive : negative) += 1;
    for (int d = 0; d < 200; ++d) {
      Eigen::Vector4d u(normal(rng), normal(rng), normal(rng), normal(rng));
      u.normalize();
      double h = 0.0;
      for (int j = 0; j < n; ++j) {
        if (std::find(failed.begin(), failed.end(), j) != failed.end()) continue;
        h += p.max_thrust_N[static_cast<std::size_t>(j)] * std::max(0.0, u.dot(p.per_thrust.col(j)));
      }
      ASSERT_GE(h - u(0) * p.weight_N, margin - 1e-9 * p.weight_N) << "trial " << trial;
    }
  }
  EXPECT_GT(positive, 10);
  EXPECT_GT(negative, 5);
  // Failures only shrink the set: the healthy margin is the largest (one rotor may leave the
  // binding facet where it was; a whole module does not).
  const double healthy = control_margin(p, {});
  EXPECT_GE(healthy, control_margin(p, std::vector<int>{0}));
  EXPECT_GT(healthy, control_margin(p, std::vector<int>{0, 1, 2, 3}) + 1e-3);
}

// The independent check: the same polytope from its 2^n vertices. Every hyperplane through four
// affinely independent vertices with all the vertices on one side is a facet of their hull; the
// margin is the smallest of (offset - n.G) over those. For 5 and 6 live rotors of a 1-assembly
// (32 and 64 vertices: every quadruple), feasible and not.
TEST(ControlMargin, EqualsTheMarginOfTheVertexHull) {
  const HoverProblem p = problem_of_level(1);
  const auto n = static_cast<int>(p.rotor_count());
  const Eigen::Vector4d G(p.weight_N, 0, 0, 0);
  std::mt19937_64 rng(11);
  int checked = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const int live = 5 + trial % 2;
    std::vector<int> ids(static_cast<std::size_t>(n));
    std::iota(ids.begin(), ids.end(), 0);
    std::shuffle(ids.begin(), ids.end(), rng);
    const std::vector<int> failed(ids.begin() + live, ids.end());
    // The vertices: every subset of the live generators at their maximum.
    std::vector<Eigen::Vector4d> v;
    for (int mask = 0; mask < (1 << live); ++mask) {
      Eigen::Vector4d x = Eigen::Vector4d::Zero();
      for (int b = 0; b < live; ++b)
        if (mask & (1 << b)) x += p.max_thrust_N[static_cast<std::size_t>(ids[static_cast<std::size_t>(b)])] *
                                  p.per_thrust.col(ids[static_cast<std::size_t>(b)]);
      v.push_back(x);
    }
    double hull = 1e300, scale = 0;
    for (const auto& x : v) scale = std::max(scale, x.norm());
    const std::size_t m = v.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = a + 1; b < m; ++b)
        for (std::size_t c = b + 1; c < m; ++c)
          for (std::size_t d = c + 1; d < m; ++d) {
            Eigen::Matrix<double, 3, 4> e;
            e.row(0) = (v[b] - v[a]).transpose();
            e.row(1) = (v[c] - v[a]).transpose();
            e.row(2) = (v[d] - v[a]).transpose();
            // The normal: the null space of the three differences (cofactors).
            Eigen::Vector4d normal;
            for (int k = 0; k < 4; ++k) {
              Eigen::Matrix3d minor;
              for (int r = 0, col = 0; col < 4; ++col) {
                if (col == k) continue;
                minor.col(r++) = e.col(col);
              }
              normal(k) = (k % 2 == 0 ? 1.0 : -1.0) * minor.determinant();
            }
            if (!(normal.norm() > 1e-9 * scale * scale * scale)) continue;
            normal.normalize();
            const double offset = normal.dot(v[a]);
            double above = -1e300, below = 1e300;
            for (const auto& x : v) {
              above = std::max(above, normal.dot(x) - offset);
              below = std::min(below, normal.dot(x) - offset);
            }
            const double tol = 1e-9 * scale;
            if (above <= tol) hull = std::min(hull, offset - normal.dot(G));     // all below: outward normal
            if (below >= -tol) hull = std::min(hull, -offset + normal.dot(G));  // all above: -normal outward
          }
    const double margin = control_margin(p, failed);
    EXPECT_NEAR(margin, hull, 1e-9 * p.weight_N) << live << " live rotors, trial " << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

}  // namespace
}  // namespace ftasim::assembly

namespace ftasim::assembly {
namespace {

// The certified interval holds the exact margin: level 2 cut into 1-assemblies (16 rotors) and
// level 3 into 2-assemblies, healthy and with failure sets that keep hover and that do not.
TEST(ControlMarginBounds, IntervalHoldsTheExactMargin) {
  struct Case {
    int level, group;
    std::vector<int> failed;
  };
  const std::vector<Case> cases = {{2, 16, {}},
                                   {2, 16, {0, 1, 2, 3}},
                                   {2, 16, {5, 9, 22, 40, 41, 63}},
                                   {2, 16, {16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 53, 55}},
                                   {3, 64, {}}};
  int inside = 0, outside = 0;
  for (const Case& c : cases) {
    const HoverProblem p = problem_of_level(c.level);
    const HoverFeasibility h = hover_feasibility(p, c.failed);
    const HoverReserves r = hover_reserves(p, c.failed, h);
    const double exact = control_margin(p, c.failed);
    MarginBudget budget;
    budget.group_rotors = c.group;
    budget.node_limit = 2000;
    const MarginBounds b = control_margin_bounds(p, c.failed, budget, h.feasible ? &r : nullptr);
    const double tol = 1e-9 * p.weight_N;
    EXPECT_LE(b.lower, exact + tol) << c.level << " with " << c.failed.size() << " failed";
    EXPECT_GE(b.upper, exact - tol) << c.level << " with " << c.failed.size() << " failed";
    EXPECT_EQ(b.lower > 0, h.feasible);
    (h.feasible ? inside : outside) += 1;
    if (c.failed.empty() && c.group == 64) {
      // On a healthy assembly cut into 2-assemblies the split closes the interval (levels 4 and 5
      // too: docs/faults.md).
      EXPECT_NEAR(b.lower, exact, 1e-9 * exact);
      EXPECT_NEAR(b.upper, exact, 1e-9 * exact);
    } else if (c.failed.empty()) {
      // 1-assemblies are thinner in yaw each than their sum: within a few per cent.
      EXPECT_GT(b.lower, 0.95 * exact);
    }
  }
  EXPECT_GE(inside, 3);
  EXPECT_GE(outside, 1);
}

}  // namespace
}  // namespace ftasim::assembly
