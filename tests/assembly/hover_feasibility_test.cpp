// Tests of assembly/hover_feasibility: the Clp LP against closed cases and against the flight allocator's can_hover over random failure sets.
#include "assembly/hover_feasibility.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/module_spec.h"

namespace ftasim::assembly {
namespace {

struct Case {
  ModuleSpec spec;
  AssemblyMass mass;
  std::vector<Rotor> rotors;
  HoverProblem problem;
  Effectiveness b;  // per F = w^2, for can_hover
};

Case make_case(int level) {
  Case c;
  c.spec.rotor.speed_min_rad_s = 0.0;  // PHYSICS.md's fault model (section 1b)
  c.mass = assembly_mass(c.spec, level);
  c.rotors = assembly_rotors(c.spec, level);
  const RotorSpec& r = c.spec.rotor;
  c.problem = fault_analysis_problem(c.spec, level);
  c.b = effectiveness_matrix(c.rotors, c.mass.total.com_m, r.k_thrust_N_per_rad2s2, r.k_drag_Nm_per_rad2s2);
  return c;
}

// The allocation is a hover: within the bounds, failed rotors at 0, the wrench met to 1e-9 of its scale.
void expect_hover(const Case& c, const HoverFeasibility& h, const std::vector<int>& failed) {
  ASSERT_TRUE(h.feasible);
  ASSERT_EQ(h.thrust_N.size(), c.rotors.size());
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  double scale = 0;
  for (std::size_t j = 0; j < h.thrust_N.size(); ++j) {
    const double t = h.thrust_N[j];
    EXPECT_GE(t, -1e-9);
    EXPECT_LE(t, c.problem.max_thrust_N[j] * (1 + 1e-9));
    if (std::find(failed.begin(), failed.end(), static_cast<int>(j)) != failed.end()) {
      EXPECT_NEAR(t, 0.0, 1e-9);
    }
    w += t * c.problem.per_thrust.col(static_cast<Eigen::Index>(j));
    scale += std::abs(t) * c.problem.per_thrust.col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff();
  }
  EXPECT_NEAR(w(0), c.problem.weight_N, 1e-7 * scale);
  EXPECT_LT(w.tail<3>().cwiseAbs().maxCoeff(), 1e-7 * scale);
}

TEST(HoverFeasibility, ALoneTetracopterHoversHealthyAndWithNoRotorFailed) {
  const Case c = make_case(0);
  const HoverFeasibility healthy = hover_feasibility(c.problem, {});
  expect_hover(c, healthy, {});
  // Four rotors, four equations: the hover is the one solution of the 4 x 4 system (three corner
  // rotors share the load equally, the centre one, of other efficiency, carries more).
  const Eigen::Matrix4d C = c.problem.per_thrust;
  const Eigen::Vector4d t = C.fullPivLu().solve(Eigen::Vector4d(c.problem.weight_N, 0, 0, 0));
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(healthy.thrust_N[static_cast<std::size_t>(j)], t(j), 1e-9 * c.problem.weight_N) << j;
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(hover_feasibility(c.problem, std::vector<int>{k}).feasible) << k;
}

TEST(HoverFeasibility, PerThrustColumnsAreTheEffectivenessOverEtaKt) {
  const Case c = make_case(1);
  for (Eigen::Index j = 0; j < c.b.cols(); ++j) {
    const double eta_kt = c.rotors[static_cast<std::size_t>(j)].efficiency * c.spec.rotor.k_thrust_N_per_rad2s2;
    EXPECT_LT((c.problem.per_thrust.col(j) * eta_kt - c.b.col(j)).cwiseAbs().maxCoeff(), 1e-15);
  }
  // The paper's identical rotors: one reaction ratio, one bound.
  const HoverProblem same = hover_problem(c.rotors, c.mass.total.com_m, c.spec.rotor, c.problem.weight_N, 7.5);
  for (Eigen::Index j = 0; j < same.rotor_count(); ++j) {
    EXPECT_EQ(same.max_thrust_N[static_cast<std::size_t>(j)], 7.5);
    EXPECT_NEAR(std::abs(same.per_thrust(3, j)), c.spec.rotor.k_drag_Nm_per_rad2s2 / c.spec.rotor.k_thrust_N_per_rad2s2, 1e-12);
  }
}

// The LP and the flight allocator (lexicographic least squares, assembly/allocation.h) decide
// hover feasibility by different algorithms on the same model: they must agree on every set.
TEST(HoverFeasibility, AgreesWithTheFlightAllocatorOverRandomFailureSets) {
  for (const int level : {1, 2}) {
    const Case c = make_case(level);
    const auto n = static_cast<int>(c.rotors.size());
    const double f_max = c.spec.rotor.speed_max_rad_s * c.spec.rotor.speed_max_rad_s;
    std::mt19937_64 rng(20261218 + level);
    int feasible = 0, infeasible = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const int k = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(level == 1 ? 12 : 48));
      std::vector<int> ids(static_cast<std::size_t>(n));
      std::iota(ids.begin(), ids.end(), 0);
      std::shuffle(ids.begin(), ids.end(), rng);
      const std::vector<int> failed(ids.begin(), ids.begin() + k);
      std::vector<double> lower(static_cast<std::size_t>(n), 0.0), upper(static_cast<std::size_t>(n), f_max);
      for (const int j : failed) upper[static_cast<std::size_t>(j)] = 0.0;
      const bool allocator = can_hover(c.b, c.problem.weight_N, lower, upper);
      const HoverFeasibility lp = hover_feasibility(c.problem, failed);
      EXPECT_EQ(lp.feasible, allocator) << "level " << level << ", " << k << " failed, trial " << trial;
      if (lp.feasible) expect_hover(c, lp, failed);
      (lp.feasible ? feasible : infeasible) += 1;
    }
    // Both answers occur, so the agreement says something.
    EXPECT_GT(feasible, 30) << level;
    EXPECT_GT(infeasible, 30) << level;
  }
}

// Four rotors: the wrench fixes the thrusts, t = C^-1 w, so each reserve is where the first
// rotor reaches a bound along t = C^-1 (hover + s e_row): a closed form against the LP's.
TEST(HoverFeasibility, ReservesOfALoneTetracopterMatchTheirClosedForm) {
  const Case c = make_case(0);
  const Eigen::Matrix4d C = c.problem.per_thrust;
  const auto lu = C.fullPivLu();
  const Eigen::Vector4d hover = lu.solve(Eigen::Vector4d(c.problem.weight_N, 0, 0, 0));
  // The largest s >= 0 with 0 <= hover + s d <= max along direction d.
  const auto reach = [&](const Eigen::Vector4d& d) {
    double s = 1e300;
    for (int j = 0; j < 4; ++j) {
      const double hi = c.problem.max_thrust_N[static_cast<std::size_t>(j)];
      if (d(j) > 0) s = std::min(s, (hi - hover(j)) / d(j));
      if (d(j) < 0) s = std::min(s, -hover(j) / d(j));
    }
    return s;
  };
  double expected[4][2];
  for (int row = 0; row < 4; ++row) {
    const Eigen::Vector4d d = lu.solve(Eigen::Vector4d::Unit(row));
    expected[row][0] = reach(d);
    expected[row][1] = reach(-d);
  }
  const HoverReserves r = hover_reserves(c.problem, {}, hover_feasibility(c.problem, {}));
  const double tol = 1e-7 * c.problem.weight_N;
  EXPECT_NEAR(r.thrust_up_N, expected[0][0], tol);
  EXPECT_NEAR(r.thrust_down_N, std::min(expected[0][1], c.problem.weight_N), tol);
  EXPECT_NEAR(r.roll_Nm, std::min(expected[1][0], expected[1][1]), tol);
  EXPECT_NEAR(r.pitch_Nm, std::min(expected[2][0], expected[2][1]), tol);
  EXPECT_NEAR(r.yaw_Nm, std::min(expected[3][0], expected[3][1]), tol);
  EXPECT_GT(r.yaw_Nm, 0.0);
  // No hover, no reserve.
  const std::vector<int> one{0};
  const HoverReserves none = hover_reserves(c.problem, one, hover_feasibility(c.problem, one));
  EXPECT_EQ(none.thrust_up_N, 0.0);
  EXPECT_EQ(none.roll_Nm, 0.0);
}

TEST(HoverFeasibility, AFailedIndexOutsideTheSetIsRefused) {
  const Case c = make_case(0);
  EXPECT_THROW(hover_feasibility(c.problem, std::vector<int>{4}), std::invalid_argument);
}

}  // namespace
}  // namespace ftasim::assembly
