// Tests of assembly/module_geometry: the Tetracopter's sizes and rotor layout (PHYSICS.md 1, 1a).
#include "assembly/module_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "assembly/tetrahedron.h"

namespace ftasim::assembly {
namespace {

TEST(ModuleGeometry, SizesFollowTheSubmoduleEdge) {
  const ModuleGeometry g = module_geometry(ModuleSpec{});
  EXPECT_DOUBLE_EQ(g.submodule_edge_m, 0.24455);
  EXPECT_DOUBLE_EQ(g.module_edge_m, 2 * 0.24455);
  EXPECT_NEAR(g.module_circumradius_m, 0.5 * std::sqrt(1.5) * 0.4891, 1e-15);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      EXPECT_NEAR((g.vertices_B[i] - g.vertices_B[j]).norm(), g.module_edge_m, 1e-14);
      // Neighbouring submodules touch at one vertex, so their centres are one submodule edge apart.
      EXPECT_NEAR((g.submodule_centres_B[i] - g.submodule_centres_B[j]).norm(), g.submodule_edge_m, 1e-14);
    }
}

TEST(ModuleGeometry, RotorsSitWhereTheMeasurementsSay) {
  ModuleSpec spec;
  const ModuleGeometry g = module_geometry(spec);
  const double bottom_centre_z = -g.submodule_circumradius_m / 3.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& pos = g.rotors[k].pos_B;
    EXPECT_NEAR(std::hypot(pos.x(), pos.y()), 0.1304, 1e-15);  // mu
    EXPECT_NEAR(pos.z(), bottom_centre_z, 1e-15);
    // Same azimuth as p_k.
    const Eigen::Vector3d& p = vertex_directions()[k];
    EXPECT_NEAR(std::atan2(pos.y(), pos.x()), std::atan2(p.y(), p.x()), 1e-14);
  }
  EXPECT_NEAR(g.rotors[3].pos_B.x(), 0.0, 1e-15);
  EXPECT_NEAR(g.rotors[3].pos_B.y(), 0.0, 1e-15);
  EXPECT_NEAR(g.rotors[3].pos_B.z() - g.rotors[0].pos_B.z(), 0.1688, 1e-15);  // h
}

TEST(ModuleGeometry, SpinsAndEfficienciesPerRotor) {
  ModuleSpec spec;
  const ModuleGeometry g = module_geometry(spec);
  // Rotors 1 and 3 counter-clockwise, 2 and 4 clockwise; top rotor keeps 56 %, lower ones 38 %.
  EXPECT_EQ(g.rotors[0].spin, 1);
  EXPECT_EQ(g.rotors[1].spin, -1);
  EXPECT_EQ(g.rotors[2].spin, 1);
  EXPECT_EQ(g.rotors[3].spin, -1);
  EXPECT_DOUBLE_EQ(g.rotors[3].efficiency, 0.56);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(g.rotors[k].efficiency, 0.38);
  for (const auto& r : g.rotors) EXPECT_EQ(r.axis_B, Eigen::Vector3d::UnitZ());
  spec.rotor.spin = {-1, 1, -1, 1};
  EXPECT_EQ(module_geometry(spec).rotors[0].spin, -1);
}

}  // namespace
}  // namespace ftasim::assembly
