// Tests of planning/airspace: obstacle distances against dense surface samples, and what blocks a sphere (ground, bounds, reservations by window and owner).
#include "planning/airspace.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/obstacle_shapes.h"

namespace ftasim::planning {
namespace {

using ftasim::testing::box;
using ftasim::testing::cylinder;

// Points on the obstacle's surface, a dense grid of each face, built from its definition alone
// (corners turned by the yaw; the cylinder's side, top and bottom in polar steps).
std::vector<Eigen::Vector3d> surface_points(const scenario::Obstacle& o, int n) {
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d c(o.centre_m[0], o.centre_m[1], o.centre_m[2]);
  if (o.shape == scenario::ObstacleShape::Box) {
    const double y = o.yaw_deg * std::numbers::pi / 180.0;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d h(o.size_m[0] / 2, o.size_m[1] / 2, o.size_m[2] / 2);
    for (int axis = 0; axis < 3; ++axis)
      for (const double side : {-1.0, 1.0})
        for (int i = 0; i <= n; ++i)
          for (int j = 0; j <= n; ++j) {
            Eigen::Vector3d q;
            q[axis] = side * h[axis];
            q[(axis + 1) % 3] = h[(axis + 1) % 3] * (2.0 * i / n - 1.0);
            q[(axis + 2) % 3] = h[(axis + 2) % 3] * (2.0 * j / n - 1.0);
            pts.push_back(c + R * q);
          }
  } else {
    for (int i = 0; i < 4 * n; ++i) {
      const double a = 2 * std::numbers::pi * i / (4 * n);
      for (int j = 0; j <= n; ++j) {
        const double z = o.height_m * (static_cast<double>(j) / n - 0.5);
        pts.push_back(c + Eigen::Vector3d(o.radius_m * std::cos(a), o.radius_m * std::sin(a), z));
        const double r = o.radius_m * j / n;  // the end caps
        pts.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), o.height_m / 2));
        pts.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -o.height_m / 2));
      }
    }
  }
  return pts;
}

void expect_distances_match_the_surface(const scenario::Obstacle& o, double grid_error_m) {
  const std::vector<Eigen::Vector3d> surface = surface_points(o, 60);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  int inside = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p = Eigen::Vector3d(o.centre_m[0], o.centre_m[1], o.centre_m[2]) + Eigen::Vector3d(u(rng), u(rng), u(rng));
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& s : surface) nearest = std::min(nearest, (p - s).norm());
    const double d = obstacle_distance_m(o, p);
    EXPECT_NEAR(std::abs(d), nearest, grid_error_m) << p.transpose();
    EXPECT_GE(nearest + 1e-12, std::abs(d)) << "a surface point is never nearer than the exact distance";
    inside += d < 0;
  }
  EXPECT_GT(inside, 0);
}

TEST(ObstacleDistance, BoxTurnedByItsYawAgreesWithItsSurfaceSampled) {
  expect_distances_match_the_surface(box({1.0, -2.0, 1.5}, {2.0, 1.0, 3.0}, 30.0), 0.035);
  expect_distances_match_the_surface(box({0.0, 0.0, 0.5}, {0.4, 3.0, 1.0}, -75.0), 0.035);
}

TEST(ObstacleDistance, VerticalCylinderAgreesWithItsSurfaceSampled) {
  expect_distances_match_the_surface(cylinder({2.0, 1.0, 2.0}, 0.6, 4.0), 0.04);
}

TEST(ObstacleDistance, InsideIsNegativeByTheDepthToTheNearestFace) {
  EXPECT_DOUBLE_EQ(obstacle_distance_m(box({0, 0, 1}, {2, 4, 2}, 0), Eigen::Vector3d(0.5, 0, 1)), -0.5);
  EXPECT_DOUBLE_EQ(obstacle_distance_m(cylinder({0, 0, 2}, 1.0, 4.0), Eigen::Vector3d(0.25, 0, 2)), -0.75);
  EXPECT_NEAR(obstacle_distance_m(cylinder({0, 0, 2}, 1.0, 4.0), Eigen::Vector3d(0, 0, 3.9)), -0.1, 1e-15);
}

Airspace field() {
  return Airspace({cylinder({0, 0, 2}, 0.5, 4.0)}, Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 8));
}

TEST(Airspace, TheGroundTheBoundsAndTheObstaclesBlockASphere) {
  const Airspace air = field();
  const Window w{0, 10, 1};
  EXPECT_TRUE(air.free({3, 3, 1.0}, 0.5, 0.15, w));
  EXPECT_FALSE(air.free({3, 3, 0.6}, 0.5, 0.15, w));  // 0.1 m above the clearance from the ground
  EXPECT_TRUE(air.free({3, 3, 0.66}, 0.5, 0.15, w));
  EXPECT_FALSE(air.free({1.1, 0, 1.0}, 0.5, 0.15, w));  // 0.6 m from the pillar's axis: into it
  EXPECT_TRUE(air.free({1.16, 0, 1.0}, 0.5, 0.15, w));
  EXPECT_FALSE(air.free({10.5, 0, 1.0}, 0.5, 0.15, w));  // out of bounds
}

TEST(Airspace, AReservationBlocksOnlyWindowsThatOverlapItAndNotItsOwner) {
  Airspace air = field();
  Reservation r;
  r.owner = 2;
  r.begin_s = 5.0;
  r.end_s = 8.0;
  r.radius_m = 0.5;
  r.centres = {Eigen::Vector3d(3, -3, 2), Eigen::Vector3d(3, 3, 2)};  // a swept segment
  air.reserve(r);
  const Eigen::Vector3d beside(4.1, 0.0, 2.0);  // 1.1 m from the segment: 0.1 short of 0.5 + 0.5 + 0.15
  EXPECT_FALSE(air.free(beside, 0.5, 0.15, Window{7.0, 9.0, 1, 1}));
  EXPECT_FALSE(air.free(beside, 0.5, 0.15, Window{0.0, 5.0, 1, 1}));  // touching windows overlap
  EXPECT_TRUE(air.free(beside, 0.5, 0.15, Window{0.0, 4.9, 1, 1}));
  EXPECT_TRUE(air.free(beside, 0.5, 0.15, Window{8.1, 20.0, 1, 1}));
  EXPECT_TRUE(air.free(beside, 0.5, 0.15, Window{6.0, 7.0, 2, 1}));   // its own
  EXPECT_TRUE(air.free(beside, 0.5, 0.15, Window{6.0, 7.0, 0, 4}));   // a group's, owners 0..3
  EXPECT_FALSE(air.free(beside, 0.5, 0.15, Window{6.0, 7.0, 3, 4}));  // owners 3..6
  EXPECT_TRUE(air.free(Eigen::Vector3d(4.2, 0, 2), 0.5, 0.15, Window{7.0, 9.0, 1, 1}));
  EXPECT_EQ(air.blocking(beside, 0.5, 0.15, Window{7.0, 9.0, 1, 1}), std::vector<int>{0});
  EXPECT_NEAR(air.reservation_distance_m(air.reservations()[0], beside), 0.6, 1e-12);
}

}  // namespace
}  // namespace ftasim::planning
