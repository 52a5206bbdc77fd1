// The rotors of an n-assembly in flat rotor order.
#include "assembly/rotor_set.h"

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"

namespace ftasim::assembly {

std::vector<Rotor> assembly_rotors(const ModuleSpec& spec, int level) {
  const ModuleGeometry g = module_geometry(spec);
  const std::int64_t modules = modules_in_level(level);
  std::vector<Rotor> rotors;
  rotors.reserve(static_cast<std::size_t>(4 * modules));
  for (std::int64_t m = 0; m < modules; ++m) {
    const ModuleId id{static_cast<std::int32_t>(m)};
    const Eigen::Vector3d centre = module_centre_lattice(id, level).position(g.submodule_circumradius_m);
    for (int k = 1; k <= 4; ++k) {
      const RotorGeometry& r = g.rotors[k - 1];
      rotors.push_back(Rotor{RotorId::of(id, k), centre + r.pos_B, r.axis_B, r.spin, r.efficiency});
    }
  }
  return rotors;
}

}  // namespace ftasim::assembly
