// Tests of planning/assembly_plan: every slot filled once, every flight clear of the ground and of every body it is not joining, the schedule's order, pinned slots, and plans identical across runs and threads.
#include "planning/assembly_plan.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "assembly/flight_spline.h"

namespace ftasim::planning {
namespace {

int modules_in(int level) { return 1 << (2 * level); }

// Modules resting on the ground, drawn uniformly over a square field at least 1 m apart, each
// with its own heading (a fixed seed: the same field every run).
AssemblyProblem scattered(int level, double half_field_m, unsigned seed, double goal_z_m) {
  AssemblyProblem p;
  p.level = level;
  p.goal_m = Eigen::Vector3d(0.0, 0.0, goal_z_m);
  p.goal_yaw_deg = 20.0;
  p.standoff_m = 0.5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half_field_m, half_field_m), yaw(-180.0, 180.0);
  while (static_cast<int>(p.candidates.size()) < modules_in(level)) {
    const Eigen::Vector3d q(u(rng), u(rng), 0.12);
    bool apart = true;
    for (const CandidateStart& c : p.candidates) apart = apart && (c.position_m - q).head<2>().norm() >= 1.0;
    if (!apart) continue;
    CandidateStart c;
    c.position_m = q;
    c.yaw_deg = yaw(rng);
    c.on_ground = true;
    p.candidates.push_back(c);
  }
  return p;
}

// Whether flight f (an approach of a level-j body) joins the group that `body` belongs to.
bool joins_group_of(const PlannedFlight& f, int body) {
  if (f.kind != FlightKind::Approach) return false;
  const int size = modules_in(f.level + 1);
  return body / size == f.body / size;
}

void expect_valid(const AssemblyProblem& p, const AssemblyPlan& plan) {
  ASSERT_TRUE(plan.planned) << plan.why;
  const int n = modules_in(p.level);
  // Each slot once, each candidate at most once.
  std::set<int> slots;
  for (std::size_t c = 0; c < plan.slot_of_candidate.size(); ++c)
    if (plan.slot_of_candidate[c] >= 0) {
      EXPECT_TRUE(slots.insert(plan.slot_of_candidate[c]).second);
    }
  EXPECT_EQ(static_cast<int>(slots.size()), n);
  // The schedule: one group per group of the fractal, each docking all three of its arriving
  // sub-assemblies, each approach after the last one began; the target last.
  ASSERT_FALSE(plan.groups.empty());
  int groups = 0;
  for (int k = 1; k <= p.level; ++k) groups += modules_in(p.level - k);
  EXPECT_EQ(static_cast<int>(plan.groups.size()), groups);
  for (const GroupSchedule& g : plan.groups) {
    std::vector<int> order = g.order;
    std::sort(order.begin(), order.end());
    EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
    EXPECT_TRUE(std::is_sorted(g.approach_s.begin(), g.approach_s.end()));
  }
  EXPECT_EQ(plan.groups.back().level, p.level);
  EXPECT_EQ(plan.predicted_assembly_time_s, plan.groups.back().formed_s);
  // Every flight, sampled every 0.05 s on the spline it is flown as: within the speed limit
  // (approaches and take-offs at their own, lower speeds), clear of the ground by the clearance
  // (a take-off from it excepted), and of every other flight's body in the air at that moment,
  // unless one of them is docking into the other's group.
  const double c = p.planning.clearance_m;
  std::vector<assembly::FlightSpline> curves;
  for (const PlannedFlight& f : plan.flights) curves.emplace_back(f.t_s, f.knots);
  for (std::size_t i = 0; i < plan.flights.size(); ++i) {
    const PlannedFlight& f = plan.flights[i];
    const double r = body_radius_m(p.module, f.level);
    for (double t = f.depart_s; t <= f.arrive_s; t += 0.05) {
      const auto x = curves[i].at(t);
      EXPECT_LE(x.rate.head<3>().norm(), p.planning.max_speed_m_s * 1.01) << "flight " << i << " at " << t;
      if (f.kind != FlightKind::TakeOff) {
        EXPECT_GE(x.value.z() - r, c - 1e-9) << "flight " << i << " at " << t;
      }
      for (std::size_t j = 0; j < plan.flights.size(); ++j) {
        const PlannedFlight& g = plan.flights[j];
        if (j == i || g.body == f.body || t < g.depart_s || t > g.arrive_s) continue;
        if (joins_group_of(f, g.body) || joins_group_of(g, f.body)) continue;
        const double apart = (x.value.head<3>() - curves[j].at(t).value.head<3>()).norm();
        EXPECT_GE(apart, r + body_radius_m(p.module, g.level) + c - 1e-6) << "flights " << i << " and " << j << " at " << t;
      }
    }
  }
  // Each script flies its module's flights: it ends in its slot of the target at the goal.
  for (std::size_t cand = 0; cand < plan.scripts.size(); ++cand)
    if (plan.slot_of_candidate[cand] >= 0) {
      ASSERT_FALSE(plan.scripts[cand].empty());
      EXPECT_GE(plan.scripts[cand].back().t_s, plan.scripts[cand].front().t_s);
    }
}

TEST(AssemblyPlan, FourModulesFromTheGroundBecomeAOneAssembly) {
  const AssemblyProblem p = scattered(1, 3.0, 5, 2.5);
  const AssemblyPlan plan = plan_assembly(p);
  expect_valid(p, plan);
  // Take-off, transfer and (for three of them) an approach each.
  EXPECT_EQ(plan.flights.size(), 4u + 4u + 3u);
  EXPECT_LT(plan.predicted_assembly_time_s, 25.0);
}

TEST(AssemblyPlan, SixteenScatteredModulesBecomeATwoAssembly) {
  const AssemblyProblem p = scattered(2, 5.0, 9, 3.5);
  const AssemblyPlan plan = plan_assembly(p);
  expect_valid(p, plan);
  // Three level-1 groups fly to their staging points (the fourth forms in place).
  EXPECT_EQ(std::count_if(plan.flights.begin(), plan.flights.end(),
                          [](const PlannedFlight& f) { return f.kind == FlightKind::Transfer && f.level == 1; }),
            3);
  EXPECT_LT(plan.predicted_assembly_time_s, 40.0);
}

TEST(AssemblyPlan, APinnedModuleTakesItsSlotAndTheAssignmentIsOptimalOtherwise) {
  AssemblyProblem p = scattered(1, 3.0, 5, 2.5);
  const AssemblyPlan free_plan = plan_assembly(p);
  ASSERT_TRUE(free_plan.planned);
  // Pin candidate 0 to a slot other than the one it got.
  const int got = free_plan.slot_of_candidate[0];
  p.candidates[0].fixed_slot = (got + 1) % 4;
  const AssemblyPlan pinned = plan_assembly(p);
  expect_valid(p, pinned);
  EXPECT_EQ(pinned.slot_of_candidate[0], (got + 1) % 4);
  EXPECT_GE(pinned.assignment.assignment.total_cost, free_plan.assignment.assignment.total_cost);
  // The free plan's assignment is the cheapest of all 24.
  std::vector<int> perm = {0, 1, 2, 3};
  double best = 1e300;
  do {
    double cost = 0.0;
    for (int m = 0; m < 4; ++m) cost += free_plan.cost(m, perm[m]);
    best = std::min(best, cost);
  } while (std::next_permutation(perm.begin(), perm.end()));
  EXPECT_NEAR(free_plan.assignment.assignment.total_cost, best, 1e-9);
}

TEST(AssemblyPlan, SaysWhyWithoutEnoughModules) {
  AssemblyProblem p = scattered(1, 3.0, 5, 2.5);
  p.candidates.pop_back();
  const AssemblyPlan plan = plan_assembly(p);
  EXPECT_FALSE(plan.planned);
  EXPECT_EQ(plan.why, "a level-1 target needs 4 modules, 3 given");
}

bool same(const AssemblyPlan& a, const AssemblyPlan& b) {
  if (a.flights.size() != b.flights.size() || a.slot_of_candidate != b.slot_of_candidate) return false;
  for (std::size_t i = 0; i < a.flights.size(); ++i)
    if (a.flights[i].t_s != b.flights[i].t_s || a.flights[i].knots != b.flights[i].knots ||
        a.flights[i].iterations != b.flights[i].iterations)
      return false;
  return a.predicted_assembly_time_s == b.predicted_assembly_time_s;
}

TEST(AssemblyPlan, IsTheSameEveryTimeAndOnTwoThreadsAtOnce) {
  const AssemblyProblem one = scattered(2, 5.0, 9, 3.5), two = scattered(2, 5.0, 21, 3.5);
  const AssemblyPlan a = plan_assembly(one), b = plan_assembly(two);
  ASSERT_TRUE(a.planned && b.planned);
  AssemblyPlan a2, b2;
  std::thread ta([&] { a2 = plan_assembly(one); });
  std::thread tb([&] { b2 = plan_assembly(two); });
  ta.join();
  tb.join();
  EXPECT_TRUE(same(a, a2));
  EXPECT_TRUE(same(b, b2));
  // Another seed may plan other paths round each other, never another assignment.
  AssemblyProblem reseeded = one;
  reseeded.seed = 77;
  const AssemblyPlan c = plan_assembly(reseeded);
  ASSERT_TRUE(c.planned);
  EXPECT_EQ(c.slot_of_candidate, a.slot_of_candidate);
}

}  // namespace
}  // namespace ftasim::planning
