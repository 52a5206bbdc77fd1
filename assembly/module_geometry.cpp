// The Tetracopter in its own body frame, built from the generation rule and the measured rotor offsets.
#include "assembly/module_geometry.h"

#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

ModuleGeometry module_geometry(const ModuleSpec& spec) {
  const auto& p = vertex_directions();
  ModuleGeometry g;
  g.submodule_edge_m = spec.geometry.submodule_edge_m;
  g.submodule_circumradius_m = circumradius_m(g.submodule_edge_m);
  g.module_edge_m = 2.0 * g.submodule_edge_m;
  g.module_circumradius_m = 2.0 * g.submodule_circumradius_m;
  for (int i = 0; i < 4; ++i) {
    g.submodule_centres_B[i] = g.submodule_circumradius_m * p[i];
    g.vertices_B[i] = g.module_circumradius_m * p[i];
  }
  // Lower rotors lie in the plane through the bottom submodules' centres, mu out along p_k's
  // horizontal direction; the top rotor is on the axis, h above that plane. The measured mu and
  // h differ from the submodule centres' own offsets (the motors are not at the centroids).
  const double lower_plane_z = g.submodule_centres_B[0].z();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d horizontal = Eigen::Vector3d(p[k].x(), p[k].y(), 0.0).normalized();
    g.rotors[k].pos_B = spec.geometry.rotor_radial_m * horizontal + Eigen::Vector3d(0, 0, lower_plane_z);
  }
  g.rotors[3].pos_B = Eigen::Vector3d(0, 0, lower_plane_z + spec.geometry.rotor_plane_gap_m);
  for (int k = 0; k < 4; ++k) {
    g.rotors[k].axis_B = Eigen::Vector3d::UnitZ();
    g.rotors[k].spin = spec.rotor.spin[k];
    g.rotors[k].efficiency = spec.rotor.efficiency[k];
  }
  return g;
}

}  // namespace ftasim::assembly
