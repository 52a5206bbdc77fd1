// The generation rule: module, submodule and port positions of an n-assembly on the exact lattice.
#include "assembly/fractal.h"

namespace ftasim::assembly {

LatticePoint module_centre_lattice(ModuleId m, int level) {
  LatticePoint c;
  // Sub-assembly d at level l+1 is translated by 2^l r p_d, and r = 2 r_a.
  for (int l = 0; l < level; ++l) c.add(module_digit(m, l), std::int64_t{2} << l);
  return c;
}

LatticePoint group_centre_lattice(int level, int first_module, int target_level) {
  // As module_centre_lattice, with only the digits above `level`: sub-assembly d at level l+1 is
  // translated by 2^l r p_d, r = 2 r_a.
  LatticePoint c;
  const ModuleId m{first_module};
  for (int l = level; l < target_level; ++l) c.add(module_digit(m, l), std::int64_t{2} << l);
  return c;
}

LatticePoint submodule_centre_lattice(ModuleId m, int level, int s) {
  return module_centre_lattice(m, level).add(s, 1);
}

LatticePoint module_vertex_lattice(ModuleId m, int level, int j) {
  return module_centre_lattice(m, level).add(j, 2);
}

std::vector<Port> assembly_ports(int level) {
  std::vector<Port> ports;
  for (int L = 1; L <= level; ++L) {
    const std::int64_t group_size = modules_in_level(L);
    const std::int64_t sub_size = modules_in_level(L - 1);
    const std::int64_t groups = modules_in_level(level - L);
    // Within a sub-assembly, the corner module towards direction j has all lower digits j.
    const std::int64_t all_ones = (sub_size - 1) / 3;
    for (std::int64_t g = 0; g < groups; ++g) {
      for (int a = 0; a < 4; ++a) {
        for (int b = a + 1; b < 4; ++b) {
          Port p;
          p.level = L;
          p.group = static_cast<int>(g);
          p.sub_a = a;
          p.sub_b = b;
          p.module_a = ModuleId{static_cast<std::int32_t>(g * group_size + a * sub_size + b * all_ones)};
          p.module_b = ModuleId{static_cast<std::int32_t>(g * group_size + b * sub_size + a * all_ones)};
          p.vertex_a = b;
          p.vertex_b = a;
          p.point = module_vertex_lattice(p.module_a, level, b);
          ports.push_back(p);
        }
      }
    }
  }
  return ports;
}

}  // namespace ftasim::assembly
