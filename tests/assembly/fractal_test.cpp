// Tests of assembly/fractal: the generation rule, module ids and the docking ports.
#include "assembly/fractal.h"

#include <map>
#include <unordered_map>

#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

// The generation rule written independently, in metres: the (n+1)-assembly is four n-assemblies
// translated by 2^n r p_i; the id's top digit picks the translation.
Eigen::Vector3d centre_by_rule(int module, int level, double r) {
  if (level == 0) return Eigen::Vector3d::Zero();
  const int sub_size = 1 << (2 * (level - 1));
  const int top_digit = module / sub_size;
  return centre_by_rule(module % sub_size, level - 1, r) + std::ldexp(r, level - 1) * vertex_directions()[top_digit];
}

constexpr double kSubmoduleCircumradius = 0.149756;  // any length works; lattice unit r_a

TEST(Fractal, ModuleCentresFollowTheGenerationRule) {
  const double r = 2.0 * kSubmoduleCircumradius;  // module circumradius
  for (int level = 0; level <= 4; ++level) {
    for (int m = 0; m < (1 << (2 * level)); ++m) {
      const Eigen::Vector3d c = module_centre_lattice(ModuleId{m}, level).position(kSubmoduleCircumradius);
      EXPECT_LT((c - centre_by_rule(m, level, r)).norm(), 1e-12) << "level " << level << " module " << m;
    }
  }
}

TEST(Fractal, CentroidOfModulesIsTheGeometricCentre) {
  for (int level = 1; level <= 4; ++level) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const int modules = 1 << (2 * level);
    for (int m = 0; m < modules; ++m) sum += module_centre_lattice(ModuleId{m}, level).position(1.0);
    EXPECT_LT(sum.norm() / modules, 1e-12);
  }
}

TEST(Fractal, DigitsNameSubAssemblies) {
  // In a 1-assembly, module d sits in direction p_{d+1}; module 3 is the top one.
  for (int d = 0; d < 4; ++d) {
    const Eigen::Vector3d c = module_centre_lattice(ModuleId{d}, 1).position(1.0);
    EXPECT_LT((c.normalized() - vertex_directions()[d]).norm(), 1e-14);
  }
  // In a 2-assembly the top digit is the most significant: module 13 = (3, 1) lies in the top
  // sub-assembly, in that sub-assembly's p_2 corner.
  const Eigen::Vector3d c13 = module_centre_lattice(ModuleId{13}, 2).position(1.0);
  const Eigen::Vector3d expected = 4.0 * vertex_directions()[3] + 2.0 * vertex_directions()[1];
  EXPECT_LT((c13 - expected).norm(), 1e-14);
}

TEST(Fractal, CornerModulesHoldTheAssemblyVertices) {
  for (int level = 0; level <= 4; ++level) {
    for (int j = 0; j < 4; ++j) {
      int corner = 0;  // all digits j
      for (int l = 0; l < level; ++l) corner = 4 * corner + j;
      LatticePoint big_vertex;
      big_vertex.add(j, std::int64_t{2} << level);  // the assembly's circumradius is 2^(n+1) r_a
      EXPECT_EQ(module_vertex_lattice(ModuleId{corner}, level, j), big_vertex);
    }
  }
}

TEST(Fractal, PortCountIsTwoTimesFourToTheNMinusOne) {
  // Six ports per group of four, 4^(n-L) groups at level L: sum 6 (4^n - 1) / 3.
  for (int level = 0; level <= 5; ++level)
    EXPECT_EQ(static_cast<std::int64_t>(assembly_ports(level).size()), 2 * (modules_in_level(level) - 1));
}

TEST(Fractal, PortsAreExactlyTheVerticesSharedByTwoModules) {
  for (int level = 1; level <= 4; ++level) {
    std::unordered_map<LatticePoint, std::vector<std::pair<int, int>>, LatticePointHash> owners;
    for (int m = 0; m < (1 << (2 * level)); ++m)
      for (int j = 0; j < 4; ++j) owners[module_vertex_lattice(ModuleId{m}, level, j)].push_back({m, j});
    // A Sierpinski tetrahedron of 4^n cells has 4 V(n-1) - 6 = 2 * 4^n + 2 distinct vertices.
    EXPECT_EQ(static_cast<std::int64_t>(owners.size()), 2 * modules_in_level(level) + 2);
    std::size_t shared = 0;
    for (const auto& [point, who] : owners) {
      ASSERT_LE(who.size(), 2u);
      shared += who.size() == 2;
    }
    const auto ports = assembly_ports(level);
    EXPECT_EQ(shared, ports.size());
    for (const auto& p : ports) {
      const auto& who = owners.at(p.point);
      ASSERT_EQ(who.size(), 2u);
      EXPECT_EQ(who[0], std::make_pair(p.module_a.value, p.vertex_a));
      EXPECT_EQ(who[1], std::make_pair(p.module_b.value, p.vertex_b));
    }
  }
}

TEST(Fractal, PortsSitAtTheMidpointsOfTheGroupEdges) {
  const int level = 3;
  const double r = 2.0;  // module circumradius in lattice units
  for (const auto& p : assembly_ports(level)) {
    // Group centre: the module-id digits above level L, by the rule; port at 2^(L-1) r (p_a + p_b) from it.
    const int first_module = p.group << (2 * p.level);
    Eigen::Vector3d group_centre = centre_by_rule(first_module, level, r) - centre_by_rule(0, p.level, r);
    const Eigen::Vector3d expected =
        group_centre + std::ldexp(r, p.level - 1) * (vertex_directions()[p.sub_a] + vertex_directions()[p.sub_b]);
    EXPECT_LT((p.point.position(1.0) - expected).norm(), 1e-12);
    EXPECT_EQ(p.module_a.value >> (2 * (p.level - 1)) & 3, p.sub_a);
    EXPECT_EQ(p.module_b.value >> (2 * (p.level - 1)) & 3, p.sub_b);
  }
}

}  // namespace
}  // namespace ftasim::assembly

namespace ftasim::assembly {
namespace {

// A group's centre is the centroid of its modules' centres (the fractal is symmetric about
// every group's centre), its own module's centre at level 0, and the origin for the whole.
TEST(Fractal, GroupCentreIsTheCentroidOfItsModules) {
  const int target = 3;
  for (int level = 0; level <= target; ++level) {
    const int size = 1 << (2 * level);
    for (int first = 0; first < (1 << (2 * target)); first += size) {
      std::int64_t sum[3] = {0, 0, 0};
      for (int m = first; m < first + size; ++m) {
        const LatticePoint c = module_centre_lattice(ModuleId{m}, target);
        for (int i = 0; i < 3; ++i) sum[i] += c.c[i];
      }
      const LatticePoint g = group_centre_lattice(level, first, target);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(g.c[i] * size, sum[i]) << level << " " << first << " " << i;
    }
  }
  EXPECT_EQ(group_centre_lattice(0, 37, target), module_centre_lattice(ModuleId{37}, target));
  EXPECT_EQ(group_centre_lattice(target, 0, target), LatticePoint{});
}

}  // namespace
}  // namespace ftasim::assembly
