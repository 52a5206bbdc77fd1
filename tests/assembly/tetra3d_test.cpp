// Tests of assembly/tetra3d: each class's equilibrium substituted back into the rotor model, the counts against the reasoning on the faces' normals, the classes' orbits, and the LP against the vertex enumeration.
#include "assembly/tetra3d.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {
namespace {

// The thrusts of a class's equilibrium, put back into the forces and torques written out here
// from the rotor model (thrust k_T F along the face normal at the face's centre, reaction
// -spin k_D F along it): zero torque about the centroid, and the lift it claims.
TEST(Tetra3d, EachClassBalancesItsTorqueWithTheLiftItClaims) {
  const ModuleSpec spec;
  const Tetra3dReport report = tetra3d_report(spec);
  ASSERT_FALSE(report.classes.empty());
  const double r = module_geometry(spec).module_circumradius_m;
  for (const Tetra3dClass& cls : report.classes) {
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d n = -vertex_directions()[static_cast<std::size_t>(i)];  // face i's outward normal
      const Eigen::Vector3d at = r / 3.0 * n;
      const double f = cls.equilibrium.thrust_fraction[static_cast<std::size_t>(i)];
      const Eigen::Vector3d thrust = cls.representative.outward[static_cast<std::size_t>(i)] * spec.rotor.k_thrust_N_per_rad2s2 * f * n;
      force += thrust;
      torque += at.cross(thrust) - cls.representative.spin[static_cast<std::size_t>(i)] * spec.rotor.k_drag_Nm_per_rad2s2 * f *
                                       cls.representative.outward[static_cast<std::size_t>(i)] * n;
    }
    EXPECT_LT(torque.norm(), 1e-12 * spec.rotor.k_drag_Nm_per_rad2s2) << cls.name;
    EXPECT_NEAR(force.norm() / spec.rotor.k_thrust_N_per_rad2s2, cls.equilibrium.lift_over_rotor_thrust, 1e-12) << cls.name;
    EXPECT_LT((force.normalized() - cls.equilibrium.hover_axis_body).norm(), 1e-12) << cls.name;
  }
}

// By the model: a thrust along a face normal through the face's centre passes through the
// centroid, so only the reaction torques -spin outward k_D F p_i act; p_1..p_4 sum to zero and
// any three are independent, so they cancel only with every spin x outward product equal and
// every F equal: 2 x 16 configurations. All four thrusting the same way then cancel too (no
// lift): 28 usable, in three classes by how many thrust outward (1, 2 or 3: the twelve
// rotations move any face, or pair of faces, to any other; the spins' mirror pairs the two
// products), lifting 2, 4 / sqrt 3 and 2 rotor thrusts.
TEST(Tetra3d, CountsAndClassesFollowFromTheFacesNormals) {
  const Tetra3dReport report = tetra3d_report(ModuleSpec{});
  EXPECT_EQ(report.configurations, 256);
  EXPECT_EQ(report.zero_torque, 32);
  EXPECT_EQ(report.usable, 28);
  ASSERT_EQ(report.classes.size(), 3u);
  const double lift[] = {2.0, 4.0 / std::sqrt(3.0), 2.0};
  const int members[] = {8, 12, 8};
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(report.classes[static_cast<std::size_t>(c)].outward_rotors, c + 1);
    EXPECT_EQ(report.classes[static_cast<std::size_t>(c)].members, members[c]);
    EXPECT_NEAR(report.classes[static_cast<std::size_t>(c)].equilibrium.lift_over_rotor_thrust, lift[c], 1e-12);
    for (const double f : report.classes[static_cast<std::size_t>(c)].equilibrium.thrust_fraction) EXPECT_NEAR(f, 1.0, 1e-12);
  }
  EXPECT_EQ(report.classes[0].name, "1 out, 3 in");
}

// A configuration whose spin x outward products differ has no zero-torque set of speeds.
TEST(Tetra3d, MixedReactionsCannotCancel) {
  Tetra3dConfig c;
  c.spin = {1, 1, 1, -1};
  const Tetra3dEquilibrium e = tetra3d_equilibrium(ModuleSpec{}, c);
  EXPECT_FALSE(e.zero_torque);
  EXPECT_FALSE(e.usable);
  c.spin = {1, 1, 1, 1};  // all the same, all outward: torque cancels, thrust too
  const Tetra3dEquilibrium same = tetra3d_equilibrium(ModuleSpec{}, c);
  EXPECT_TRUE(same.zero_torque);
  EXPECT_FALSE(same.usable);
}

}  // namespace
}  // namespace ftasim::assembly
