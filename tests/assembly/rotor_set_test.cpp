// Tests of assembly/rotor_set: flat rotor ids, positions and spins of an n-assembly.
#include "assembly/rotor_set.h"

#include <set>

#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"

namespace ftasim::assembly {
namespace {

TEST(RotorSet, FlatIndexIsFourMPlusKMinusOne) {
  for (int n = 0; n <= 3; ++n) {
    const auto rotors = assembly_rotors(ModuleSpec{}, n);
    ASSERT_EQ(static_cast<std::int64_t>(rotors.size()), 4 * modules_in_level(n));
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      EXPECT_EQ(rotors[i].id.value, static_cast<int>(i));
      EXPECT_EQ(rotors[i].id.module().value, static_cast<int>(i / 4));
      EXPECT_EQ(rotors[i].id.k(), static_cast<int>(i % 4) + 1);
    }
  }
  EXPECT_EQ(RotorId::of(ModuleId{5}, 3).value, 22);
}

TEST(RotorSet, RotorsRideOnTheirModules) {
  const ModuleSpec spec;
  const ModuleGeometry g = module_geometry(spec);
  const auto rotors = assembly_rotors(spec, 2);
  for (const auto& r : rotors) {
    const Eigen::Vector3d centre = module_centre_lattice(r.id.module(), 2).position(g.submodule_circumradius_m);
    EXPECT_LT((r.pos_m - centre - g.rotors[r.id.k() - 1].pos_B).norm(), 1e-14);
    EXPECT_EQ(r.axis, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(r.spin, spec.rotor.spin[r.id.k() - 1]);
  }
}

TEST(RotorSet, SpinsBalanceAndNoRotorIsAboveAnother) {
  for (int n = 0; n <= 3; ++n) {
    const auto rotors = assembly_rotors(ModuleSpec{}, n);
    int spin_sum = 0;
    std::set<std::pair<long long, long long>> columns;
    for (const auto& r : rotors) {
      spin_sum += r.spin;
      columns.insert({std::llround(r.pos_m.x() * 1e6), std::llround(r.pos_m.y() * 1e6)});
    }
    EXPECT_EQ(spin_sum, 0);
    EXPECT_EQ(columns.size(), rotors.size()) << "two rotors share a vertical axis at level " << n;
  }
}

}  // namespace
}  // namespace ftasim::assembly
