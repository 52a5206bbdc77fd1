// Tests of assembly/docking_pair on module sets alone: which groups the target joins, the ports, the arriving side and the slot.
#include "assembly/docking_pair.h"

#include <vector>

#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

std::vector<ModuleId> ids(std::initializer_list<int> v) {
  std::vector<ModuleId> out;
  for (const int m : v) out.push_back(ModuleId{m});
  return out;
}

TEST(AssemblyDockingPair, TwoModulesOfALevelOneTargetMeetAtOnePort) {
  const auto a = ids({0}), b = ids({1});
  const auto pair = docking_pair({0, 0, a}, {0, 1, b}, 1, 0.2);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->group_level, 1);
  EXPECT_EQ(pair->ports.size(), 1u);
  EXPECT_EQ(pair->arriving, 1);  // the same size: the one holding the higher sub-assembly
  EXPECT_EQ(pair->arriving_sub, 1);
  // The slot: the arriving module's centre less the receiving one's, r_a = 0.1 m per lattice unit.
  LatticePoint d;
  const LatticePoint ga = group_centre_lattice(0, 1, 1), gr = group_centre_lattice(0, 0, 1);
  for (int i = 0; i < 3; ++i) d.c[i] = ga.c[i] - gr.c[i];
  EXPECT_EQ(pair->slot_lattice, d);
  EXPECT_TRUE(pair->slot_offset_m.isApprox(d.position(0.1)));
}

TEST(AssemblyDockingPair, AThreeModuleGroupReceivesItsLastAtThreePorts) {
  const auto three = ids({0, 1, 2}), last = ids({3});
  const auto pair = docking_pair({1, 0, three}, {0, 3, last}, 1, 0.2);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->ports.size(), 3u);
  EXPECT_EQ(pair->arriving, 1);  // fewer modules arrives
}

TEST(AssemblyDockingPair, SharedModulesPartialSubAssembliesAndStrangersAreRefused) {
  const auto a = ids({0}), shared = ids({0, 1});
  EXPECT_FALSE(docking_pair({0, 0, a}, {1, 0, shared}, 1, 0.2));
  // Level 2: modules 0 and 4 lie in different 1-assemblies, and neither is a whole one.
  const auto m0 = ids({0}), m4 = ids({4});
  EXPECT_FALSE(docking_pair({0, 0, m0}, {0, 4, m4}, 2, 0.2));
  // Two whole 1-assemblies of a 2-assembly do meet (at a level-2 port).
  const auto low = ids({0, 1, 2, 3}), high = ids({4, 5, 6, 7});
  const auto pair = docking_pair({1, 0, low}, {1, 4, high}, 2, 0.2);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->group_level, 2);
  for (const Port& p : pair->ports) EXPECT_EQ(p.level, 2);
}

}  // namespace
}  // namespace ftasim::assembly
