// Tests of assembly/disks: the grid pair search against brute force, and the per-level figures against hand-derived formulas.
#include "assembly/disks.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

DiskPairs brute_force(const std::vector<Disk>& disks, double tol) {
  DiskPairs p;
  for (std::size_t i = 0; i < disks.size(); ++i)
    for (std::size_t j = i + 1; j < disks.size(); ++j) {
      const double d = (disks[i].centre_m - disks[j].centre_m).norm();
      const double reach = disks[i].radius_m + disks[j].radius_m;
      if (std::abs(d - reach) <= tol) ++p.touching;
      else if (d < reach) ++p.overlapping;
    }
  return p;
}

TEST(Disks, HandCases) {
  const std::vector<Disk> touching{{{0, 0}, 1.0}, {{2.0, 0}, 1.0}};
  const std::vector<Disk> overlapping{{{0, 0}, 1.0}, {{1.5, 0}, 0.6}};
  const std::vector<Disk> apart{{{0, 0}, 1.0}, {{0, 2.1}, 1.0}};
  const std::vector<Disk> nearly{{{0, 0}, 1.0}, {{2.0 - 1e-8, 0}, 1.0}};  // 1e-8 inside: overlapping
  EXPECT_EQ(disk_pairs(touching).touching, 1);
  EXPECT_EQ(disk_pairs(touching).overlapping, 0);
  EXPECT_EQ(disk_pairs(overlapping).overlapping, 1);
  EXPECT_EQ(disk_pairs(apart).overlapping + disk_pairs(apart).touching, 0);
  EXPECT_EQ(disk_pairs(nearly).overlapping, 1);
  EXPECT_EQ(disk_pairs(nearly, 1e-7).touching, 1);
}

TEST(Disks, GridSearchEqualsBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), rad(0.05, 0.3);
  std::vector<Disk> disks;
  for (int i = 0; i < 600; ++i) disks.push_back({{pos(rng), pos(rng)}, rad(rng)});
  // Exactly touching pairs across cell boundaries and at negative coordinates too.
  disks.push_back({{-0.6, -0.6}, 0.3});
  disks.push_back({{0.0, -0.6}, 0.3});
  const DiskPairs grid = disk_pairs(disks, 1e-9), bf = brute_force(disks, 1e-9);
  EXPECT_GT(bf.overlapping, 0);
  EXPECT_EQ(grid.overlapping, bf.overlapping);
  EXPECT_EQ(grid.touching, bf.touching);
}

// Hand derivation. Projected on the horizontal plane, submodule centres of an n-assembly are
// (a / sqrt 3) sum_l 2^l u_{d_l} over k = n + 1 digits, u_1..u_3 the unit vectors at 0, 120, 240
// deg and u_4 = 0: points of the unit triangular lattice, and every incircle has radius 1/2 in
// those units. So disks touch exactly when their centres are lattice neighbours, and never
// overlap (the points are distinct). Writing P_k = 2 P_{k-1} + {0, u_1, u_2, u_3}: each point of
// P_{k-1} becomes a tripod with 3 neighbour pairs, and two tripods at 2s, 2s' are neighbours only
// when s - s' is a unit vector, giving 3 pairs each. So E_k = 3 * 4^(k-1) + 3 E_(k-1), E_0 = 0:
// E_k = 3 (4^k - 3^k). The area ratio: 4^k disks of area pi a^2 / 12 over a base triangle of edge
// 2^k a: pi / (3 sqrt 3) at every level.
TEST(Disks, IncircleFiguresFollowTheHandDerivedFormulas) {
  const ModuleSpec spec;
  for (int n = 0; n <= 5; ++n) {
    const DiskReport r = disk_report(spec, n);
    const auto k = n + 1;
    EXPECT_EQ(r.rotors, std::llround(std::pow(4.0, k)));
    EXPECT_EQ(r.overlapping_pairs, 0) << "level " << n;
    EXPECT_EQ(r.touching_pairs, 3 * (std::llround(std::pow(4.0, k)) - std::llround(std::pow(3.0, k)))) << "level " << n;
    EXPECT_NEAR(r.disk_area_over_base_area, std::numbers::pi / (3.0 * std::sqrt(3.0)), 1e-12);
  }
}

// Real propellers: radius R at the real hubs. The nearest hubs are mu apart inside a module and
// (with A = a / sqrt 3 and module centres 2A apart in projection) 2A - mu or
// sqrt((2A - mu)^2 + mu^2 - (2A - mu) mu) across modules; all exceed 2R = 0.127 m for the default
// mu = 0.1304 m. The area ratio is 4 pi R^2 / (sqrt 3 a^2) at every level.
TEST(Disks, PropellerFiguresFollowTheRotorLayout) {
  ModuleSpec spec;
  const double a = spec.geometry.submodule_edge_m, R = spec.rotor.radius_m;
  for (int n = 0; n <= 4; ++n) {
    const DiskReport r = disk_report(spec, n);
    EXPECT_EQ(r.prop_overlapping_pairs, 0);
    EXPECT_EQ(r.prop_touching_pairs, 0);
    EXPECT_NEAR(r.prop_disk_area_over_base_area, 4.0 * std::numbers::pi * R * R / (std::sqrt(3.0) * a * a), 1e-12);
  }
  // Propellers larger than mu / 2 but below the cross-module gaps: exactly the three top-bottom
  // pairs inside each module overlap.
  spec.rotor.radius_m = 0.066;
  for (int n = 0; n <= 4; ++n)
    EXPECT_EQ(disk_report(spec, n).prop_overlapping_pairs, 3 * std::llround(std::pow(4.0, n)));
}

}  // namespace
}  // namespace ftasim::assembly
