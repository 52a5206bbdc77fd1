// Which two groups of modules the target assembly joins, and how: the docking pair's ports, slot axis and slot offset, on module sets alone.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/fractal.h"
#include "assembly/ids.h"

namespace ftasim::assembly {

// Two bodies that are neighbours in the target assembly and may latch now: both lie in one
// level-k group (the smallest holding them both), each is a union of complete (k-1)-sub-
// assemblies of it, and every port between them is one of that group's. The arriving body moves
// into its slot along -axis (towards the group's centre); the receiving body holds still.
struct DockingPair {
  int arriving = 0;   // 0: the first body given to docking_pair, 1: the second
  int receiving = 1;
  int group_level = 0;         // k
  int group_first_module = 0;  // the group's modules are group_first_module .. + 4^k - 1
  // The (k-1)-sub-assemblies of the group that each body holds (bit i: sub-assembly i, in
  // direction p_{i+1} from the group's centre), indexed like `arriving`.
  std::array<unsigned, 2> subs = {0, 0};
  // The arriving body's sub-assembly 0..3 (its slot direction is p_{arriving_sub+1}), or -1
  // when it holds two (two halves of a group docking at four ports at once).
  int arriving_sub = -1;
  // Unit slot axis in the receiving body's frame, from the group's centre towards the arriving
  // body's part of it: p_{arriving_sub+1}, or the normalised sum of its sub-assemblies' p_i.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  std::vector<Port> ports;  // every port between the two bodies: all close at the latch
  // The arriving body's exact slot pose relative to the receiving body: the offset from the
  // receiving body's G to the arriving body's G in the receiving body's frame (the relative
  // attitude is the identity: every module of the assembly has the same attitude). In lattice
  // units of the submodule circumradius r_a, and in metres.
  LatticePoint slot_lattice;
  Eigen::Vector3d slot_offset_m = Eigen::Vector3d::Zero();
};

// A body as the docking rule sees it: the level-`level` group at `first_module` whose `modules`
// (ids in the target assembly) it holds; frame G at the group's centre.
struct GroupMembers {
  int level = 0;
  int first_module = 0;
  std::span<const ModuleId> modules;
};

// Whether groups a and b (their `modules`, ids in the level-`target_level` assembly) may dock,
// and how. nullopt when no port joins them, when they are not each a union of complete
// sub-assemblies of the smallest group holding both, or when they share a module. The arriving
// body is the one with fewer modules; of two the same size, the one holding the higher
// sub-assembly. Frame G of each body is the centre of its group (`level`, `first_module`).
// module_circumradius_m converts the slot from lattice units to metres.
std::optional<DockingPair> docking_pair(const GroupMembers& a, const GroupMembers& b, int target_level,
                                        double module_circumradius_m);

}  // namespace ftasim::assembly
