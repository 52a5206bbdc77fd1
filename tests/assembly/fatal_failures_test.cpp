// Tests of assembly/fatal_failures: the facet pass against exhaustive subset search, the symmetries, the certificates and the bounds beyond level 3.
#include "assembly/fatal_failures.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "assembly/module_spec.h"

namespace ftasim::assembly {
namespace {

HoverProblem fault_problem(int level, double mass_kg = 0.0, double identical_N = 0.0) {
  return fault_analysis_problem(ModuleSpec{}, level, mass_kg, identical_N);
}

// Two independent exact answers at level 1: every failure set in increasing size by the hover
// LP, and the facet-normal pass; over masses and both rotor models, so that the answer moves.
TEST(FatalFailures, FacetPassAgreesWithExhaustiveSubsetSearchAtLevelOne) {
  std::vector<int> seen;
  for (const double identical_N : {0.0, 4.5})
    for (const double mass_kg : {2.0, 3.1, 4.0, 5.0, 6.0}) {
      const HoverProblem p = fault_problem(1, mass_kg, identical_N);
      const FatalSearch exhaustive = exhaustive_min_fatal(p, hover_symmetries(p), 16);
      const FatalSearch facets = min_fatal_failures(p);
      ASSERT_TRUE(exhaustive.proven);
      EXPECT_TRUE(facets.proven);
      EXPECT_EQ(facets.lower_bound_by, "facets");
      EXPECT_EQ(exhaustive.upper_bound, facets.upper_bound) << mass_kg << " kg, identical " << identical_N;
      EXPECT_FALSE(hover_feasibility(p, facets.example_fatal_set).feasible);
      EXPECT_FALSE(hover_feasibility(p, exhaustive.example_fatal_set).feasible);
      seen.push_back(facets.upper_bound);
    }
  // The cases span more than one answer (else the comparison would be weak).
  std::sort(seen.begin(), seen.end());
  EXPECT_GE(std::unique(seen.begin(), seen.end()) - seen.begin(), 3);
}

// The symmetry reduction skips sets, never answers: with the identity alone the search checks
// more sets and finds the same size. Each symmetry maps feasibility onto itself.
TEST(FatalFailures, SymmetriesPreserveFeasibilityAndTheReductionKeepsTheAnswer) {
  const HoverProblem p = fault_problem(1, 4.0);
  const auto symmetries = hover_symmetries(p);
  // The identity and one mirror in a vertical plane (spins kept; rotor 0 to rotor 10):
  // the modules' spins (+, -, + below, - on top) rule out the threefold turn.
  ASSERT_EQ(symmetries.size(), 2u);
  EXPECT_EQ(symmetries[0][5], 5);
  EXPECT_EQ(symmetries[1][0], 10);
  const std::vector<std::vector<int>> identity(symmetries.begin(), symmetries.begin() + 1);
  const FatalSearch reduced = exhaustive_min_fatal(p, symmetries, 16), full = exhaustive_min_fatal(p, identity, 16);
  EXPECT_EQ(reduced.upper_bound, full.upper_bound);
  EXPECT_LT(reduced.nodes, full.nodes);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<int> ids(16);
    std::iota(ids.begin(), ids.end(), 0);
    std::shuffle(ids.begin(), ids.end(), rng);
    const std::vector<int> set(ids.begin(), ids.begin() + 3 + trial % 4);
    const bool feasible = hover_feasibility(p, set).feasible;
    for (const auto& sigma : symmetries) {
      std::vector<int> image;
      for (const int j : set) image.push_back(sigma[static_cast<std::size_t>(j)]);
      EXPECT_EQ(hover_feasibility(p, image).feasible, feasible);
    }
  }
}

// Level 2: the example is fatal, it is minimal (each of its subsets one smaller keeps hover),
// and no random set or greedy direction finds a smaller fatal one.
TEST(FatalFailures, LevelTwoMinimumIsCertifiedAndNotBeatenBySampling) {
  const HoverProblem p = fault_problem(2);
  const FatalSearch s = min_fatal_failures(p);
  ASSERT_TRUE(s.proven);
  ASSERT_EQ(static_cast<int>(s.example_fatal_set.size()), s.upper_bound);
  EXPECT_GT(s.upper_bound, 4);
  EXPECT_FALSE(hover_feasibility(p, s.example_fatal_set).feasible);
  for (std::size_t drop = 0; drop < s.example_fatal_set.size(); ++drop) {
    std::vector<int> smaller = s.example_fatal_set;
    smaller.erase(smaller.begin() + static_cast<std::ptrdiff_t>(drop));
    EXPECT_TRUE(hover_feasibility(p, smaller).feasible) << "without rotor " << s.example_fatal_set[drop];
  }
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<int> ids(64);
    std::iota(ids.begin(), ids.end(), 0);
    std::shuffle(ids.begin(), ids.end(), rng);
    // Half the draws whole sub-assemblies first (the example's kind), half anywhere.
    if (trial % 2 == 0) {
      const int sub = static_cast<int>(rng() % 4);
      std::stable_partition(ids.begin(), ids.end(), [sub](int j) { return j / 16 == sub; });
    }
    const std::vector<int> set(ids.begin(), ids.begin() + (s.upper_bound - 1));
    EXPECT_TRUE(hover_feasibility(p, set).feasible) << "trial " << trial;
  }
}

// The healthy set and a set that cannot hover at all.
TEST(FatalFailures, HealthyInfeasibleSetNeedsNoFailure) {
  const HoverProblem p = fault_problem(1, 100.0);  // far beyond what 16 rotors lift
  const FatalSearch s = min_fatal_failures(p);
  EXPECT_EQ(s.upper_bound, 0);
  EXPECT_TRUE(s.example_fatal_set.empty());
  EXPECT_TRUE(s.proven);
}

// Beyond the exact pass (forced on level 2 by a rotor limit below its 64): the bounds hold the
// exact answer, the lower one is not trivial, and the example is fatal.
TEST(FatalFailures, BoundsBeyondTheExactPassBracketTheExactAnswer) {
  const HoverProblem p = fault_problem(2);
  const FatalSearch exact = min_fatal_failures(p);
  FatalBudget budget;
  budget.node_limit = 3000;
  const FatalSearch bounded = min_fatal_failures(p, budget, 16);
  EXPECT_TRUE(bounded.lower_bound_by == "sub-assemblies" || bounded.lower_bound_by == "directions") << bounded.lower_bound_by;
  EXPECT_GE(bounded.lower_bound, 2);
  EXPECT_LE(bounded.lower_bound, exact.upper_bound);
  EXPECT_GE(bounded.upper_bound, exact.upper_bound);
  EXPECT_LE(bounded.nodes, budget.node_limit);
  EXPECT_FALSE(hover_feasibility(p, bounded.example_fatal_set).feasible);
  EXPECT_EQ(static_cast<int>(bounded.example_fatal_set.size()), bounded.upper_bound);
  // Level 3 the same way (its 2-assembly groups are a quarter of it each): bounds in order, a
  // fatal example, and a lower bound of at least 2 that the groups prove.
  const HoverProblem p3 = fault_problem(3);
  const FatalSearch b3 = min_fatal_failures(p3, budget, 64);
  EXPECT_GE(b3.lower_bound, 2);
  EXPECT_LE(b3.lower_bound, b3.upper_bound);
  EXPECT_FALSE(hover_feasibility(p3, b3.example_fatal_set).feasible);
}

// The branch and bound over directions alone: its interval holds the exact answers of levels 1
// and 2 (and the heavier 1-assembly's), its example is fatal, and its lower bound rises with
// the budget (level 2: nothing proved at 5 000 cells, 13 of 18 at 100 000, 17 at two million;
// a cell's bound loses what the contributions can change over its angle, which the zonotope's
// size makes large against a small assembly's thin margin).
TEST(FatalFailures, DirectionBranchAndBoundBracketsTheExactAnswers) {
  for (const auto& [level, mass_kg] : std::vector<std::pair<int, double>>{{1, 0.0}, {1, 5.0}, {2, 0.0}}) {
    const HoverProblem p = fault_problem(level, mass_kg);
    const int exact = min_fatal_failures(p).upper_bound;
    const FatalSearch few = direction_search_min_fatal(p, 5'000), more = direction_search_min_fatal(p, 100'000);
    for (const FatalSearch* s : {&few, &more}) {
      EXPECT_LE(s->lower_bound, exact) << level;
      ASSERT_GE(s->upper_bound, exact) << level;
      EXPECT_FALSE(hover_feasibility(p, s->example_fatal_set).feasible) << level;
    }
    EXPECT_GE(more.lower_bound, few.lower_bound);
    EXPECT_LE(more.nodes, 100'000);
    if (level == 2) {
      EXPECT_GT(more.lower_bound, few.lower_bound);
      EXPECT_GE(more.lower_bound, 10);
    }
  }
}

}  // namespace
}  // namespace ftasim::assembly
