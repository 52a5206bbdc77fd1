// Tests of assembly/tetrahedron: the axis convention of PHYSICS.md 1a and the exact lattice.
#include "assembly/tetrahedron.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

TEST(Tetrahedron, DirectionsAreUnitAndEquiangular) {
  const auto& p = vertex_directions();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p[i].norm(), 1.0, 1e-15);
    sum += p[i];
    for (int j = i + 1; j < 4; ++j) EXPECT_NEAR(p[i].dot(p[j]), -1.0 / 3.0, 1e-15);
  }
  EXPECT_LT(sum.norm(), 1e-15);
}

TEST(Tetrahedron, FollowsTheProjectConvention) {
  const auto& p = vertex_directions();
  EXPECT_EQ(p[3], Eigen::Vector3d::UnitZ());  // apex up
  EXPECT_GT(p[0].x(), 0.0);                   // p_1 in the x-z plane, positive x
  EXPECT_NEAR(p[0].y(), 0.0, 1e-15);
  // p_2 at +120 deg and p_3 at +240 deg azimuth: counter-clockwise seen from above.
  EXPECT_NEAR(std::atan2(p[1].y(), p[1].x()), 2.0 * std::numbers::pi / 3.0, 1e-14);
  EXPECT_NEAR(std::atan2(p[2].y(), p[2].x()), -2.0 * std::numbers::pi / 3.0, 1e-14);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i].z(), -1.0 / 3.0, 1e-15);  // base horizontal
}

TEST(Tetrahedron, CircumradiusGivesTheEdge) {
  const double edge = 0.4891;
  const double r = circumradius_m(edge);
  EXPECT_NEAR(r, 0.5 * std::sqrt(1.5) * edge, 1e-15);
  const auto& p = vertex_directions();
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_NEAR((r * p[i] - r * p[j]).norm(), edge, 1e-14);
}

TEST(Tetrahedron, LatticeMatchesPositions) {
  const auto& p = vertex_directions();
  LatticePoint a;
  a.add(0, 2).add(3, 5).add(1, -1);
  const Eigen::Vector3d expected = 0.3 * (2.0 * p[0] + 5.0 * p[3] - 1.0 * p[1]);
  EXPECT_LT((a.position(0.3) - expected).norm(), 1e-14);
  // Adding all four directions once returns to the origin, exactly.
  LatticePoint b;
  for (int i = 0; i < 4; ++i) b.add(i, 7);
  EXPECT_EQ(b, LatticePoint{});
  EXPECT_NE(a, b);
  EXPECT_EQ(LatticePointHash{}(b), LatticePointHash{}(LatticePoint{}));
}

}  // namespace
}  // namespace ftasim::assembly
