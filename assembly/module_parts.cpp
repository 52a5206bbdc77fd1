// The parts of one module and their composite.
#include "assembly/module_parts.h"

#include <fmt/core.h>

#include "assembly/module_geometry.h"
#include "assembly/truss.h"

namespace ftasim::assembly {

namespace {
Eigen::Vector3d vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
}  // namespace

std::vector<Part> module_parts(const ModuleSpec& spec, bool with_latch) {
  const ModuleGeometry g = module_geometry(spec);
  const PartsSpec& parts = spec.parts;
  std::vector<Part> out;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d at = g.rotors[k].pos_B;
    out.push_back({fmt::format("motor {}", k + 1), point_mass(parts.motor_kg, at)});
    out.push_back({fmt::format("esc {}", k + 1), point_mass(parts.esc_kg, at)});
    out.push_back({fmt::format("arm mount {}", k + 1), point_mass(parts.arm_mounts_kg / 4.0, at)});
    // A two-blade propeller of radius R is a rod of length 2R; averaged over a turn its inertia
    // is m R^2 / 3 about the rotor axis and m R^2 / 6 about any axis in the rotor plane.
    const double r2 = spec.rotor.radius_m * spec.rotor.radius_m;
    MassProperties prop = point_mass(parts.propeller_kg, at);
    prop.inertia_kgm2.diagonal() << parts.propeller_kg * r2 / 6.0, parts.propeller_kg * r2 / 6.0,
        parts.propeller_kg * r2 / 3.0;
    out.push_back({fmt::format("propeller {}", k + 1), prop});
  }
  // The frame of one module is the truss of a 0-assembly: 24 tubes between 10 vertices.
  const Truss frame = assembly_truss(spec.geometry.submodule_edge_m, 0);
  for (std::size_t i = 0; i < frame.members.size(); ++i) {
    const auto& [a, b] = frame.members[i];
    out.push_back({fmt::format("tube {}", i + 1), thin_rod(parts.tube_kg, frame.joints_m[a], frame.joints_m[b])});
  }
  const double per_connector = parts.connectors_kg / static_cast<double>(frame.joints_m.size());
  for (std::size_t i = 0; i < frame.joints_m.size(); ++i)
    out.push_back({fmt::format("connector {}", i + 1), point_mass(per_connector, frame.joints_m[i])});
  const Eigen::Vector3d plate = vec(parts.plate_offset_m);
  out.push_back({"battery", solid_box(parts.battery_kg, plate, vec(parts.battery_size_m))});
  out.push_back({"electronics", point_mass(parts.electronics_kg, plate)});
  out.push_back({"wiring", point_mass(parts.wiring_kg, plate)});
  if (with_latch) {
    for (int j = 0; j < 4; ++j)
      out.push_back({fmt::format("latch {}", j + 1), point_mass(spec.latch.mass_kg / 4.0, g.vertices_B[j])});
  }
  return out;
}

MassProperties module_mass_properties(const ModuleSpec& spec, bool with_latch) {
  const std::vector<Part> parts = module_parts(spec, with_latch);
  std::vector<MassProperties> bodies;
  bodies.reserve(parts.size());
  for (const auto& p : parts) bodies.push_back(p.body);
  return combine(bodies);
}

}  // namespace ftasim::assembly
