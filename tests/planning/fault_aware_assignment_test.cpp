// Tests of planning/fault_aware_assignment against exhaustive enumeration of every assignment, with one and two faulty modules and a spare.
#include "planning/fault_aware_assignment.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "assembly/control_margin.h"
#include "assembly/hover_feasibility.h"

namespace ftasim::planning {
namespace {

// The reference: every injective map of the 1-assembly's 4 slots to the candidates, its
// finished margin computed directly (the failed and derated rotors of the modules placed),
// every complete group's share checked (at level 1 only the whole), then the largest margin and
// the smallest cost among those within 1e-9 of it.
struct Reference {
  double margin = -std::numeric_limits<double>::infinity();
  double cost = std::numeric_limits<double>::infinity();
  bool feasible = false;
};

// The 1-assembly's margin with each slot's candidate in it (candidate_of_slot), the faulty ones'
// rotors failed or derated: computed directly from the hover problem.
double margin_with(const std::vector<int>& candidate_of_slot, std::span<const FaultyModule> faulty) {
  assembly::HoverProblem p = assembly::fault_analysis_problem(assembly::ModuleSpec{}, 1);
  std::vector<int> failed;
  for (int s = 0; s < 4; ++s)
    for (const FaultyModule& f : faulty) {
      if (f.module != candidate_of_slot[static_cast<std::size_t>(s)]) continue;
      for (int k = 0; k < 4; ++k) {
        if (f.thrust_factor[static_cast<std::size_t>(k)] == 0.0) failed.push_back(4 * s + k);
        else p.max_thrust_N[static_cast<std::size_t>(4 * s + k)] *= f.thrust_factor[static_cast<std::size_t>(k)];
      }
    }
  return assembly::control_margin(p, failed);
}

Reference exhaustive(const Eigen::MatrixXd& cost, std::span<const FaultyModule> faulty, double share) {
  const double healthy = assembly::control_margin(assembly::fault_analysis_problem(assembly::ModuleSpec{}, 1), {});
  const int candidates = static_cast<int>(cost.cols());
  std::vector<int> pick(static_cast<std::size_t>(candidates));
  std::iota(pick.begin(), pick.end(), 0);
  Reference best;
  do {
    double total = 0;
    for (int s = 0; s < 4; ++s) total += cost(s, pick[static_cast<std::size_t>(s)]);
    const double margin = margin_with(pick, faulty);
    if (margin < share * healthy) continue;
    const double tie = best.feasible ? 1e-9 * std::max(1.0, std::abs(best.margin)) : 0.0;
    if (!best.feasible || margin > best.margin + tie) {
      best = {margin, total, true};
    } else if (margin >= best.margin - tie && total < best.cost) {
      best.cost = total;
    }
  } while (std::next_permutation(pick.begin(), pick.end()));
  return best;
}

TEST(FaultAwareAssignment, MatchesExhaustiveEnumerationWithOneAndTwoFaultyModulesAndASpare) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uniform(1.0, 10.0);
  int cases = 0, spare_used = 0;
  for (int faulty_count = 1; faulty_count <= 2; ++faulty_count)
    for (int candidates = 4; candidates <= 5; ++candidates)
      for (int trial = 0; trial < 6; ++trial) {
        Eigen::MatrixXd cost(4, candidates);
        for (Eigen::Index r = 0; r < 4; ++r)
          for (Eigen::Index c = 0; c < candidates; ++c) cost(r, c) = uniform(rng);
        std::vector<FaultyModule> faulty;
        for (int i = 0; i < faulty_count; ++i) {
          FaultyModule f;
          f.module = (trial + 2 * i) % candidates;
          f.thrust_factor[static_cast<std::size_t>((trial + i) % 4)] = 0.5;  // one rotor at half thrust
          faulty.push_back(f);
        }
        const FaultAwareAssignment a = fault_aware_assignment(assembly::ModuleSpec{}, 1, cost, faulty, 0.25);
        const Reference ref = exhaustive(cost, faulty, 0.25);
        ASSERT_EQ(a.assignment.feasible, ref.feasible);
        if (!ref.feasible) continue;
        EXPECT_NEAR(a.margin, ref.margin, 1e-9) << faulty_count << " faulty, " << candidates << " candidates, trial " << trial;
        EXPECT_NEAR(a.assignment.total_cost, ref.cost, 1e-9) << faulty_count << " faulty, trial " << trial;
        EXPECT_NEAR(margin_with(a.assignment.candidate_of_slot, faulty), a.margin, 1e-12);
        EXPECT_LE(a.margin, a.healthy_margin + 1e-12);  // equal where the derated rotor is off the binding facet
        const auto& slots = a.assignment.candidate_of_slot;
        spare_used += std::any_of(faulty.begin(), faulty.end(), [&](const FaultyModule& f) {
          return std::find(slots.begin(), slots.end(), f.module) == slots.end();
        });
        ++cases;
      }
  EXPECT_EQ(cases, 24);
  // With a spare, leaving the faulty module out (the healthy assembly's margin) beats placing it.
  EXPECT_GT(spare_used, 0);
}

// One candidate, `module`, with all four rotors off.
std::vector<FaultyModule> dead_module(int module) {
  FaultyModule f;
  f.module = module;
  f.thrust_factor = {0.0, 0.0, 0.0, 0.0};
  return {f};
}

TEST(FaultAwareAssignment, ADeadModuleGoesToTheOneSlotWhereTheAssemblyStillHovers) {
  // A module with all four rotors off in a 1-assembly of exactly four candidates: it must take a
  // slot, and only the top one (slot 3) leaves the assembly able to hover (analyze hover: the
  // three lower modules' four rotors are each fatal, the top module's leave 0.93 of the margin).
  Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(4, 4);
  const std::vector<FaultyModule> faulty = dead_module(2);
  const FaultAwareAssignment a = fault_aware_assignment(assembly::ModuleSpec{}, 1, cost, faulty, 0.25);
  ASSERT_TRUE(a.assignment.feasible);
  EXPECT_EQ(a.assignment.candidate_of_slot[3], 2);
  EXPECT_NEAR(a.margin, assembly::control_margin(assembly::fault_analysis_problem(assembly::ModuleSpec{}, 1),
                                                 std::vector<int>{12, 13, 14, 15}),
              1e-12);
  // Asking for 95 % of the healthy margin refuses it; with a fifth, healthy candidate the dead
  // one stays out as a spare and the margin is the healthy one.
  EXPECT_FALSE(fault_aware_assignment(assembly::ModuleSpec{}, 1, cost, faulty, 0.95).assignment.feasible);
  const Eigen::MatrixXd five = Eigen::MatrixXd::Ones(4, 5);
  const FaultAwareAssignment b = fault_aware_assignment(assembly::ModuleSpec{}, 1, five, faulty, 0.95);
  ASSERT_TRUE(b.assignment.feasible);
  EXPECT_EQ(std::count(b.assignment.candidate_of_slot.begin(), b.assignment.candidate_of_slot.end(), 2), 0);
  EXPECT_NEAR(b.margin, b.healthy_margin, 1e-12);
}

TEST(FaultAwareAssignment, LevelTwoPutsADeadModuleWhereTheMarginIsHighest) {
  // 16 slots, 16 candidates of equal cost, module 5 with all rotors off: it may go only where its
  // 1-assembly, flown alone before the last docking, keeps a quarter of a healthy one's margin,
  // and there the finished margin chosen is the largest (each slot's computed directly).
  const Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(16, 16);
  const std::vector<FaultyModule> faulty = dead_module(5);
  const FaultAwareAssignment a = fault_aware_assignment(assembly::ModuleSpec{}, 2, cost, faulty, 0.25);
  ASSERT_TRUE(a.assignment.feasible);
  EXPECT_EQ(a.placements, 17);  // 16 slots and the spare's option (no spare here: not admissible)
  const assembly::HoverProblem base = assembly::fault_analysis_problem(assembly::ModuleSpec{}, 2);
  double best = -1e300;
  std::vector<int> admissible;
  const double healthy_level1 = assembly::control_margin(assembly::fault_analysis_problem(assembly::ModuleSpec{}, 1), {});
  for (int s = 0; s < 16; ++s) {
    // The slot's 1-assembly alone must keep its quarter (it flies before it docks on).
    const int local = s % 4;
    const std::vector<int> in_group{4 * local, 4 * local + 1, 4 * local + 2, 4 * local + 3};
    if (assembly::control_margin(assembly::fault_analysis_problem(assembly::ModuleSpec{}, 1), in_group) < 0.25 * healthy_level1)
      continue;
    admissible.push_back(s);
    best = std::max(best, assembly::control_margin(base, std::vector<int>{4 * s, 4 * s + 1, 4 * s + 2, 4 * s + 3}));
  }
  // Only the top module of a 1-assembly can be dead and let that 1-assembly hover.
  EXPECT_EQ(admissible, (std::vector<int>{3, 7, 11, 15}));
  EXPECT_NEAR(a.margin, best, 1e-12);
  const auto at = std::find(a.assignment.candidate_of_slot.begin(), a.assignment.candidate_of_slot.end(), 5);
  ASSERT_NE(at, a.assignment.candidate_of_slot.end());
  EXPECT_EQ((at - a.assignment.candidate_of_slot.begin()) % 4, 3);
  EXPECT_EQ(a.assignment.total_cost, 16.0);
}

// A level-0 target is one module: a faulty candidate takes it only if it keeps its share alone
// (a lone Tetracopter with a rotor off cannot hover at all), else a healthy spare does.
TEST(FaultAwareAssignment, ALoneModuleTargetTakesTheHealthyCandidate) {
  FaultyModule weak;
  weak.module = 0;
  weak.thrust_factor = {1.0, 0.0, 1.0, 1.0};
  const std::vector<FaultyModule> faulty{weak};
  Eigen::MatrixXd cost(1, 2);
  cost << 1.0, 5.0;  // the faulty one is the cheaper
  const FaultAwareAssignment a = fault_aware_assignment(assembly::ModuleSpec{}, 0, cost, faulty, 0.25);
  ASSERT_TRUE(a.assignment.feasible);
  EXPECT_EQ(a.assignment.candidate_of_slot[0], 1);
  EXPECT_FALSE(fault_aware_assignment(assembly::ModuleSpec{}, 0, Eigen::MatrixXd::Ones(1, 1), faulty, 0.25).assignment.feasible);
}

}  // namespace
}  // namespace ftasim::planning
