// Tests of assembly/mass_properties: simple parts against point-mass sums, and the parallel-axis composite.
#include "assembly/mass_properties.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

// Inertia of point masses about `point`, straight from the definition sum m (|r|^2 1 - r r^T).
Eigen::Matrix3d point_sum(const std::vector<std::pair<double, Eigen::Vector3d>>& points, const Eigen::Vector3d& point) {
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& [m, x] : points) {
    const Eigen::Vector3d r = x - point;
    inertia += m * (r.dot(r) * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return inertia;
}

TEST(MassProperties, ThinRodMatchesManyPointMasses) {
  const Eigen::Vector3d a(0.1, -0.2, 0.3), b(-0.15, 0.05, 0.4);
  const MassProperties rod = thin_rod(0.0015, a, b);
  std::vector<std::pair<double, Eigen::Vector3d>> points;
  const int n = 4000;
  for (int i = 0; i < n; ++i) points.push_back({0.0015 / n, a + (b - a) * ((i + 0.5) / n)});
  // The midpoint rule underestimates m L^2 / 12 by the factor 1 - 1/n^2.
  EXPECT_LT((rod.inertia_kgm2 - point_sum(points, rod.com_m)).norm(), 1e-6 * rod.inertia_kgm2.norm());
  EXPECT_LT((rod.com_m - 0.5 * (a + b)).norm(), 1e-15);
}

TEST(MassProperties, SolidBoxMatchesAGridOfPointMasses) {
  const Eigen::Vector3d size(0.075, 0.035, 0.030), centre(0.01, 0.0, -0.02);
  const MassProperties box = solid_box(0.22, centre, size);
  std::vector<std::pair<double, Eigen::Vector3d>> points;
  const int n = 40;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d f((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5, (k + 0.5) / n - 0.5);
        points.push_back({0.22 / (n * n * n), centre + f.cwiseProduct(size)});
      }
  EXPECT_LT((box.inertia_kgm2 - point_sum(points, centre)).norm(), 1e-3 * box.inertia_kgm2.norm());
}

TEST(MassProperties, CombineEqualsTheDefinitionForPointMasses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::pair<double, Eigen::Vector3d>> points;
  std::vector<MassProperties> bodies;
  double mass = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < 50; ++i) {
    const double m = 0.1 + 0.5 * (u(rng) + 1.0);
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    points.push_back({m, x});
    bodies.push_back(point_mass(m, x));
    mass += m;
    moment += m * x;
  }
  const MassProperties total = combine(bodies);
  EXPECT_NEAR(total.mass_kg, mass, 1e-12);
  EXPECT_LT((total.com_m - moment / mass).norm(), 1e-14);
  EXPECT_LT((total.inertia_kgm2 - point_sum(points, moment / mass)).norm(), 1e-12);
}

TEST(MassProperties, CombiningGroupsEqualsCombiningEverything) {
  const MassProperties a = thin_rod(0.3, {0, 0, 0}, {1, 0, 0});
  const MassProperties b = solid_box(0.7, {0.2, 0.5, -0.1}, {0.1, 0.2, 0.3});
  const MassProperties c = point_mass(0.4, {-0.3, 0.1, 0.9});
  const std::vector<MassProperties> ab{a, b};
  const std::vector<MassProperties> grouped{combine(ab), c};
  const std::vector<MassProperties> all{a, b, c};
  const MassProperties x = combine(grouped), y = combine(all);
  EXPECT_NEAR(x.mass_kg, y.mass_kg, 1e-15);
  EXPECT_LT((x.com_m - y.com_m).norm(), 1e-15);
  EXPECT_LT((x.inertia_kgm2 - y.inertia_kgm2).norm(), 1e-14);
}

TEST(MassProperties, TranslationKeepsInertiaAboutTheCom) {
  const MassProperties b = solid_box(1.0, {0, 0, 0}, {1, 2, 3});
  const MassProperties moved = translated(b, {5, 0, 0});
  EXPECT_EQ(moved.inertia_kgm2, b.inertia_kgm2);
  // About the old centre it gains m d^2 on the axes perpendicular to the move.
  const Eigen::Matrix3d about_origin = inertia_about_kgm2(moved, Eigen::Vector3d::Zero());
  EXPECT_NEAR(about_origin(0, 0), b.inertia_kgm2(0, 0), 1e-12);
  EXPECT_NEAR(about_origin(1, 1), b.inertia_kgm2(1, 1) + 25.0, 1e-12);
  EXPECT_NEAR(about_origin(2, 2), b.inertia_kgm2(2, 2) + 25.0, 1e-12);
}

}  // namespace
}  // namespace ftasim::assembly
