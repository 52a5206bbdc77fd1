// Tests of planning/assignment: optimal against brute force over every assignment, spares, forbidden pairs, ties and bad input.
#include "planning/assignment.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace ftasim::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The cheapest total over every injective map of slots to candidates, by enumeration.
double brute_force_cost(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  std::vector<int> pick(static_cast<std::size_t>(m));
  std::iota(pick.begin(), pick.end(), 0);
  double best = kInf;
  // Every ordered choice of n of the m candidates: permutations of all m, the first n used
  // (each choice seen (m - n)! times, which does not change the minimum).
  do {
    double total = 0;
    for (int r = 0; r < n; ++r) total += cost(r, pick[static_cast<std::size_t>(r)]);
    best = std::min(best, total);
  } while (std::next_permutation(pick.begin(), pick.end()));
  return best;
}

void expect_valid(const Eigen::MatrixXd& cost, const Assignment& a) {
  ASSERT_EQ(a.candidate_of_slot.size(), static_cast<std::size_t>(cost.rows()));
  std::vector<int> seen = a.candidate_of_slot;
  std::sort(seen.begin(), seen.end());
  EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "a candidate taken twice";
  double total = 0;
  for (Eigen::Index r = 0; r < cost.rows(); ++r) {
    const int c = a.candidate_of_slot[static_cast<std::size_t>(r)];
    ASSERT_GE(c, 0);
    ASSERT_LT(c, cost.cols());
    total += cost(r, c);
  }
  EXPECT_EQ(total, a.total_cost);
}

TEST(Assignment, MatchesBruteForceOnRandomSquareAndRectangularCases) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uniform(0.0, 10.0);
  std::uniform_int_distribution<int> small(0, 3);  // many equal costs: ties
  int cases = 0;
  for (int n = 1; n <= 6; ++n)
    for (int spares = 0; spares <= 2; ++spares)
      for (int trial = 0; trial < 12; ++trial) {
        Eigen::MatrixXd cost(n, n + spares);
        for (Eigen::Index r = 0; r < cost.rows(); ++r)
          for (Eigen::Index c = 0; c < cost.cols(); ++c) cost(r, c) = trial % 2 ? uniform(rng) : small(rng);
        const Assignment a = optimal_assignment(cost);
        ASSERT_TRUE(a.feasible);
        expect_valid(cost, a);
        EXPECT_NEAR(a.total_cost, brute_force_cost(cost), 1e-9) << n << " slots, " << spares << " spares, trial " << trial;
        ++cases;
      }
  EXPECT_EQ(cases, 6 * 3 * 12);
}

TEST(Assignment, ForbiddenPairsAreAvoidedWhereverPossible) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 10.0);
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::MatrixXd cost(5, 6);
    for (Eigen::Index r = 0; r < cost.rows(); ++r)
      for (Eigen::Index c = 0; c < cost.cols(); ++c) cost(r, c) = rng() % 3 == 0 ? kInf : uniform(rng);
    const Assignment a = optimal_assignment(cost);
    const double best = brute_force_cost(cost);
    EXPECT_EQ(a.feasible, std::isfinite(best)) << trial;
    if (a.feasible) {
      expect_valid(cost, a);
      EXPECT_NEAR(a.total_cost, best, 1e-9) << trial;
    } else {
      EXPECT_EQ(a.total_cost, kInf);
    }
  }
  // A slot no candidate may take: infeasible.
  Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(2, 3);
  cost.row(1).setConstant(kInf);
  EXPECT_FALSE(optimal_assignment(cost).feasible);
}

TEST(Assignment, IsAFunctionOfTheMatrixAndBreaksTiesByTheLowerIndex) {
  // Every assignment of a constant matrix costs the same: the first candidates are the ones used.
  const Eigen::MatrixXd flat = Eigen::MatrixXd::Constant(4, 6, 2.5);
  const Assignment a = optimal_assignment(flat);
  EXPECT_EQ(a.total_cost, 10.0);
  std::vector<int> used = a.candidate_of_slot;
  std::sort(used.begin(), used.end());
  EXPECT_EQ(used, (std::vector<int>{0, 1, 2, 3}));
  // The same input twice, the same answer, for a larger case as well (64 slots, 70 candidates).
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> coarse(0, 20);
  Eigen::MatrixXd big(64, 70);
  for (Eigen::Index r = 0; r < big.rows(); ++r)
    for (Eigen::Index c = 0; c < big.cols(); ++c) big(r, c) = coarse(rng);
  const Assignment first = optimal_assignment(big), second = optimal_assignment(big);
  EXPECT_EQ(first.candidate_of_slot, second.candidate_of_slot);
  expect_valid(big, first);
  // Optimal there too: no single swap of two slots' candidates, or of a slot's candidate for a
  // spare, lowers the total (a necessary condition brute force cannot reach at this size).
  for (int r = 0; r < 64; ++r) {
    const int cr = first.candidate_of_slot[static_cast<std::size_t>(r)];
    for (int q = r + 1; q < 64; ++q) {
      const int cq = first.candidate_of_slot[static_cast<std::size_t>(q)];
      EXPECT_GE(big(r, cq) + big(q, cr), big(r, cr) + big(q, cq));
    }
    for (int c = 0; c < 70; ++c) {
      if (std::find(first.candidate_of_slot.begin(), first.candidate_of_slot.end(), c) != first.candidate_of_slot.end()) continue;
      EXPECT_GE(big(r, c), big(r, cr));
    }
  }
}

TEST(Assignment, RefusesMoreSlotsThanCandidatesAndNaN) {
  EXPECT_THROW(optimal_assignment(Eigen::MatrixXd::Ones(3, 2)), std::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Ones(2, 2);
  nan(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(optimal_assignment(nan), std::invalid_argument);
  // No slots: nothing to assign, feasible at no cost.
  const Assignment none = optimal_assignment(Eigen::MatrixXd(0, 3));
  EXPECT_TRUE(none.feasible);
  EXPECT_EQ(none.total_cost, 0.0);
}

}  // namespace
}  // namespace ftasim::planning
