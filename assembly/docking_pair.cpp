// The docking rule on module sets: the smallest group holding both, each a union of its whole sub-assemblies, the ports between them, the slot.
#include "assembly/docking_pair.h"

#include <bit>
#include <cassert>
#include <cstdint>

#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

std::optional<DockingPair> docking_pair(const GroupMembers& a, const GroupMembers& b, int target_level,
                                        double module_circumradius_m) {
  if (a.modules.empty() || b.modules.empty() || target_level < 1) return std::nullopt;
  const std::int64_t total = modules_in_level(target_level);
  // Which body holds each module of the target: 0 none, 1 a, 2 b.
  std::vector<std::uint8_t> owner(static_cast<std::size_t>(total), 0);
  const GroupMembers* bodies[2] = {&a, &b};
  for (int i = 0; i < 2; ++i)
    for (const ModuleId m : bodies[i]->modules) {
      if (m.value < 0 || m.value >= total) return std::nullopt;
      std::uint8_t& o = owner[static_cast<std::size_t>(m.value)];
      if (o != 0) return std::nullopt;  // shared (or listed twice)
      o = static_cast<std::uint8_t>(i + 1);
    }
  // The smallest group holding both: the level above the highest base-4 digit in which any two
  // of their modules differ.
  const std::int32_t ref = a.modules.front().value;
  std::int32_t differ = 0;
  for (const GroupMembers* body : bodies)
    for (const ModuleId m : body->modules) differ |= m.value ^ ref;
  int k = 0;
  while ((differ >> (2 * k)) != 0) ++k;
  assert(k >= 1 && k <= target_level);  // two disjoint non-empty sets differ somewhere, below 4^target
  DockingPair pair;
  pair.group_level = k;
  pair.group_first_module = (ref >> (2 * k)) << (2 * k);
  // Each body a union of complete (k-1)-sub-assemblies of the group.
  const std::int64_t sub_size = modules_in_level(k - 1);
  for (int i = 0; i < 2; ++i) {
    std::array<std::int64_t, 4> count = {0, 0, 0, 0};
    for (const ModuleId m : bodies[i]->modules)
      ++count[static_cast<std::size_t>((m.value - pair.group_first_module) / sub_size)];
    for (unsigned s = 0; s < 4; ++s) {
      if (count[s] == 0) continue;
      if (count[s] != sub_size) return std::nullopt;
      pair.subs[static_cast<std::size_t>(i)] |= 1u << s;
    }
  }
  for (const Port& p : assembly_ports(target_level)) {
    const int oa = owner[static_cast<std::size_t>(p.module_a.value)];
    const int ob = owner[static_cast<std::size_t>(p.module_b.value)];
    if (oa == 0 || ob == 0 || oa == ob) continue;
    if (p.level != k) return std::nullopt;  // cannot happen for unions of whole sub-assemblies
    pair.ports.push_back(p);
  }
  if (pair.ports.empty()) return std::nullopt;
  // Fewer modules arrives; of the same size, the one holding the higher sub-assembly.
  const std::size_t na = a.modules.size(), nb = b.modules.size();
  pair.arriving = na < nb ? 0 : nb < na ? 1 : (std::bit_width(pair.subs[0]) > std::bit_width(pair.subs[1]) ? 0 : 1);
  pair.receiving = 1 - pair.arriving;
  const unsigned arriving_subs = pair.subs[static_cast<std::size_t>(pair.arriving)];
  pair.arriving_sub = std::popcount(arriving_subs) == 1 ? std::countr_zero(arriving_subs) : -1;
  const auto& p = vertex_directions();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (unsigned s = 0; s < 4; ++s)
    if (arriving_subs & (1u << s)) axis += p[s];
  pair.axis = axis.normalized();
  // The slot: exact on the lattice, then in metres (a module's circumradius is 2 r_a).
  const GroupMembers& arr = *bodies[pair.arriving];
  const GroupMembers& rec = *bodies[pair.receiving];
  const LatticePoint ga = group_centre_lattice(arr.level, arr.first_module, target_level);
  const LatticePoint gr = group_centre_lattice(rec.level, rec.first_module, target_level);
  for (int i = 0; i < 3; ++i) pair.slot_lattice.c[i] = ga.c[i] - gr.c[i];
  pair.slot_offset_m = pair.slot_lattice.position(0.5 * module_circumradius_m);
  return pair;
}

}  // namespace ftasim::assembly
