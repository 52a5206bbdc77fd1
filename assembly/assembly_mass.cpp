// Composite mass properties of an n-assembly from its own modules.
#include "assembly/assembly_mass.h"

#include <vector>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/module_parts.h"

namespace ftasim::assembly {

AssemblyMass assembly_mass(const ModuleSpec& spec, int level, std::span<const VertexMass> extra) {
  AssemblyMass out;
  out.level = level;
  out.modules = modules_in_level(level);
  out.latch = latch_on(spec.latch, level);
  out.module = module_mass_properties(spec, out.latch);
  const double unit_m = module_geometry(spec).submodule_circumradius_m;
  std::vector<MassProperties> bodies;
  bodies.reserve(static_cast<std::size_t>(out.modules) + extra.size());
  for (std::int64_t m = 0; m < out.modules; ++m) {
    const ModuleId id{static_cast<std::int32_t>(m)};
    bodies.push_back(translated(out.module, module_centre_lattice(id, level).position(unit_m)));
  }
  for (const auto& e : extra)
    bodies.push_back(point_mass(e.mass_kg, module_vertex_lattice(e.module, level, e.vertex).position(unit_m)));
  out.total = combine(bodies);
  return out;
}

}  // namespace ftasim::assembly
