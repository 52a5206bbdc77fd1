// Tests of planning/transfer_planner: straight when free, round a pillar with the clearance kept on the flown curve, a crossing transfer that waits or goes round, determinism across threads.
#include "planning/transfer_planner.h"

#include <cmath>
#include <thread>

#include <gtest/gtest.h>

namespace ftasim::planning {
namespace {

scenario::Obstacle pillar(double x, double y, double radius, double height) {
  scenario::Obstacle o;
  o.shape = scenario::ObstacleShape::Cylinder;
  o.centre_m = {x, y, height / 2};
  o.radius_m = radius;
  o.height_m = height;
  return o;
}

Airspace open_field(std::vector<scenario::Obstacle> obstacles = {}) {
  return Airspace(std::move(obstacles), Eigen::Vector3d(-8, -8, 0), Eigen::Vector3d(8, 8, 6));
}

TransferRequest request(Eigen::Vector3d from, Eigen::Vector3d to, int owner = 0, std::uint32_t seed = 11) {
  TransferRequest r;
  r.ignore_first = owner;
  r.start_m = from;
  r.goal_m = to;
  r.radius_m = 0.35;
  r.seed = seed;
  return r;
}

// The smallest clearance the flown curve keeps from the ground and the obstacles, beyond the
// body's sphere, sampled every 0.01 s: from the obstacles' definitions, not the airspace's checks.
double min_static_clearance_m(const Transfer& t, const std::vector<scenario::Obstacle>& obstacles, double radius) {
  double worst = 1e300;
  for (double s = t.depart_s; s <= t.arrive_s; s += 0.01) {
    const Eigen::Vector3d p = t.curve.spline.at(s).value.head<3>();
    worst = std::min(worst, p.z() - radius);
    for (const auto& o : obstacles) worst = std::min(worst, obstacle_distance_m(o, p) - radius);
  }
  return worst;
}

TEST(TransferPlanner, FliesStraightWhereNothingIsInTheWay) {
  const Airspace air = open_field();
  const Transfer t = plan_transfer(air, request({-5, -5, 1}, {5, 4, 3}), scenario::PlanningSpec{});
  ASSERT_TRUE(t.planned) << t.why;
  EXPECT_EQ(t.planner, "straight");
  EXPECT_EQ(t.iterations, 0);
  EXPECT_EQ(t.polyline.size(), 2u);
  EXPECT_EQ(t.depart_s, 0.0);
  EXPECT_NEAR(t.length_m, std::sqrt(100.0 + 81.0 + 4.0), 1e-12);
  EXPECT_LT((t.curve.spline.at(t.arrive_s).value.head<3>() - Eigen::Vector3d(5, 4, 3)).norm(), 1e-12);
}

TEST(TransferPlanner, GoesRoundAPillarKeepingTheClearanceOnTheFlownCurve) {
  const std::vector<scenario::Obstacle> pillars = {pillar(0, 0, 0.8, 5.5), pillar(2.5, 1.5, 0.5, 5.5)};
  const Airspace air = open_field(pillars);
  scenario::PlanningSpec settings;
  for (const scenario::Planner p : {scenario::Planner::RrtConnect, scenario::Planner::RrtStar}) {
    settings.planner = p;
    settings.iterations = p == scenario::Planner::RrtStar ? 3000 : 20000;
    const Transfer t = plan_transfer(air, request({-5, 0, 2}, {5, 0.5, 2}), settings);
    ASSERT_TRUE(t.planned) << t.why;
    EXPECT_EQ(t.planner, p == scenario::Planner::RrtStar ? "rrtstar" : "rrtconnect");
    EXPECT_GT(t.iterations, 0);
    EXPECT_GE(t.polyline.size(), 3u);
    EXPECT_GE(min_static_clearance_m(t, pillars, 0.35), settings.clearance_m - 0.005);
    // Within its limits, and not much longer than needed (simplified).
    EXPECT_LE(t.curve.peak_speed_m_s, settings.max_speed_m_s * 1.01);
    EXPECT_LE(t.curve.peak_acceleration_m_s2, settings.max_acceleration_m_s2 * 1.01);
    EXPECT_LT(t.length_m, 1.3 * 10.0);
  }
}

TEST(TransferPlanner, ACrossingTransferWaitsOrGoesRoundTheFirstOnesReservation) {
  Airspace air = open_field();
  const scenario::PlanningSpec settings;
  // The first body flies along x through the origin; the second along y through it, at the
  // same time: straight, they would meet near the middle.
  const Transfer first = plan_transfer(air, request({-5, 0, 2}, {5, 0, 2}, 1), settings);
  ASSERT_TRUE(first.planned);
  air.reserve(transfer_reservation(first, 1, 0.35));
  const TransferRequest second_request = request({0, -5, 2}, {0, 5, 2}, 2);
  const Transfer second = plan_transfer(air, second_request, settings);
  ASSERT_TRUE(second.planned) << second.why;
  const bool waited = second.depart_s > 0.0;
  const bool went_round = second.planner != "straight";
  EXPECT_TRUE(waited || went_round);
  // Whichever it did: it never comes within two spheres and the clearance of where the first
  // body is at the same moment, nor of anywhere the first flies while both are in the air.
  double nearest_same_time = 1e300;
  for (double t = second.depart_s; t <= second.arrive_s; t += 0.01) {
    const Eigen::Vector3d p = second.curve.spline.at(t).value.head<3>();
    nearest_same_time = std::min(nearest_same_time, (p - first.curve.spline.at(t).value.head<3>()).norm());
    if (t <= first.arrive_s) {
      EXPECT_GE(air.reservation_distance_m(air.reservations()[0], p), 0.35 + settings.clearance_m - 1e-9) << t;
    }
  }
  EXPECT_GT(nearest_same_time, 0.7 + settings.clearance_m);
  // Without the reservation it would have flown straight through.
  const Transfer alone = plan_transfer(open_field(), second_request, settings);
  EXPECT_EQ(alone.planner, "straight");
  EXPECT_EQ(alone.depart_s, 0.0);
}

TEST(TransferPlanner, WaitsForABodyHoldingItsGoalToLeave) {
  Airspace air = open_field();
  Reservation parked;
  parked.owner = 5;
  parked.begin_s = 0.0;
  parked.end_s = 12.0;
  parked.radius_m = 0.35;
  parked.centres = {Eigen::Vector3d(4, 0, 2)};
  air.reserve(parked);
  const Transfer t = plan_transfer(air, request({-4, 0, 2}, {4.2, 0, 2}), scenario::PlanningSpec{});
  ASSERT_TRUE(t.planned) << t.why;
  EXPECT_GT(t.depart_s, 12.0);
  EXPECT_GE(t.departures_tried, 2);
}

TEST(TransferPlanner, SaysWhyWhenTheGoalIsInsideAnObstacle) {
  const Airspace air = open_field({pillar(3, 0, 1.0, 5.0)});
  const Transfer t = plan_transfer(air, request({-4, 0, 2}, {3, 0, 2}), scenario::PlanningSpec{});
  EXPECT_FALSE(t.planned);
  EXPECT_EQ(t.why, "the goal is within the clearance of the ground or an obstacle");
}

bool same_plan(const Transfer& a, const Transfer& b) {
  return a.planned == b.planned && a.planner == b.planner && a.polyline == b.polyline && a.curve.t_s == b.curve.t_s &&
         a.curve.knots == b.curve.knots && a.iterations == b.iterations && a.depart_s == b.depart_s;
}

TEST(TransferPlanner, PlansAreTheSameInAnyOrderAndOnAnyThread) {
  const std::vector<scenario::Obstacle> pillars = {pillar(0, 0, 0.8, 5.5), pillar(0, 2.5, 0.6, 5.5), pillar(0, -2.5, 0.6, 5.5)};
  const Airspace air = open_field(pillars);
  const scenario::PlanningSpec settings;
  const TransferRequest a = request({-5, 0.5, 2}, {5, -0.3, 2.5}, 0, 101);
  const TransferRequest b = request({-5, -3, 1.5}, {5, 3, 2}, 1, 202);
  const Transfer a1 = plan_transfer(air, a, settings), b1 = plan_transfer(air, b, settings);
  ASSERT_TRUE(a1.planned && b1.planned);
  EXPECT_EQ(a1.planner, "rrtconnect");
  // The other order, then both at once on two threads, several times over.
  const Transfer b2 = plan_transfer(air, b, settings), a2 = plan_transfer(air, a, settings);
  EXPECT_TRUE(same_plan(a1, a2));
  EXPECT_TRUE(same_plan(b1, b2));
  for (int round = 0; round < 3; ++round) {
    Transfer a3, b3;
    std::thread ta([&] { a3 = plan_transfer(air, a, settings); });
    std::thread tb([&] { b3 = plan_transfer(air, b, settings); });
    ta.join();
    tb.join();
    EXPECT_TRUE(same_plan(a1, a3)) << round;
    EXPECT_TRUE(same_plan(b1, b3)) << round;
  }
  // Another seed: another (still valid) plan.
  TransferRequest a_other = a;
  a_other.seed = 7;
  const Transfer a4 = plan_transfer(air, a_other, settings);
  ASSERT_TRUE(a4.planned);
  EXPECT_FALSE(same_plan(a1, a4));
  EXPECT_GE(min_static_clearance_m(a4, pillars, 0.35), settings.clearance_m - 0.005);
}

}  // namespace
}  // namespace ftasim::planning
