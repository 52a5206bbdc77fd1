// Tests of assembly/assembly_mass: composite mass properties against a brute-force sum and a closed form.
#include "assembly/assembly_mass.h"

#include <cmath>

#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/module_parts.h"

namespace ftasim::assembly {
namespace {

// Every part of every module placed in the assembly and summed about the assembly's centre of
// mass, with no module-level composite in between.
MassProperties brute_force(const ModuleSpec& spec, int level) {
  const bool latch = latch_on(spec.latch, level);
  const auto parts = module_parts(spec, latch);
  const ModuleGeometry g = module_geometry(spec);
  double mass = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  std::vector<MassProperties> placed;
  for (int m = 0; m < (1 << (2 * level)); ++m) {
    const Eigen::Vector3d c = module_centre_lattice(ModuleId{m}, level).position(g.submodule_circumradius_m);
    for (const auto& p : parts) {
      placed.push_back(translated(p.body, c));
      mass += p.body.mass_kg;
      moment += p.body.mass_kg * (p.body.com_m + c);
    }
  }
  MassProperties out;
  out.mass_kg = mass;
  out.com_m = moment / mass;
  for (const auto& b : placed) out.inertia_kgm2 += b.inertia_kgm2 + parallel_axis_kgm2(b.mass_kg, b.com_m - out.com_m);
  return out;
}

TEST(AssemblyMass, MassGrowsAsFourToTheN) {
  const ModuleSpec spec;
  EXPECT_NEAR(assembly_mass(spec, 0).total.mass_kg, 0.740, 1e-12);  // a lone Tetracopter, no latch
  EXPECT_NEAR(assembly_mass(spec, 1).total.mass_kg, 3.1, 1e-12);    // the paper's 16-rotor FTA
  for (int n = 1; n <= 5; ++n) EXPECT_NEAR(assembly_mass(spec, n).total.mass_kg, std::pow(4.0, n) * 0.775, 1e-9);
}

TEST(AssemblyMass, LatchModesOverrideTheDefault) {
  ModuleSpec spec;
  spec.latch.mode = LatchMode::Off;
  EXPECT_NEAR(assembly_mass(spec, 1).total.mass_kg, 4 * 0.740, 1e-12);
  spec.latch.mode = LatchMode::On;
  EXPECT_NEAR(assembly_mass(spec, 0).total.mass_kg, 0.775, 1e-12);
}

TEST(AssemblyMass, MatchesTheBruteForceSumOfAllParts) {
  ModuleSpec spec;
  spec.parts.plate_offset_m = {0.004, -0.003, 0.01};  // an off-centre module com
  for (int n = 0; n <= 3; ++n) {
    const AssemblyMass am = assembly_mass(spec, n);
    const MassProperties bf = brute_force(spec, n);
    EXPECT_NEAR(am.total.mass_kg, bf.mass_kg, 1e-12 * bf.mass_kg);
    EXPECT_LT((am.total.com_m - bf.com_m).norm(), 1e-14);
    EXPECT_LT((am.total.inertia_kgm2 - bf.inertia_kgm2).norm(), 1e-10 * bf.inertia_kgm2.norm()) << "level " << n;
  }
}

TEST(AssemblyMass, ComSitsAtTheModuleComOffsetFromTheGeometricCentre) {
  ModuleSpec spec;
  spec.parts.plate_offset_m = {0.01, 0.02, -0.005};
  for (int n = 0; n <= 4; ++n) {
    const AssemblyMass am = assembly_mass(spec, n);
    EXPECT_LT((am.total.com_m - am.module.com_m).norm(), 1e-13);
  }
}

// The generation rule with the parallel-axis theorem gives I_{n+1} = 4 I_n + (8/3) m_n (2^n r)^2 1,
// since sum_i (1 - p_i p_i^T) = (8/3) 1; unrolled: I_n = 4^n I_0 + (2/9) m_0 r^2 4^n (4^n - 1) 1,
// whatever the module's own com offset (it is the same for every module).
TEST(AssemblyMass, FollowsTheClosedFormForAnyModuleComOffset) {
  for (const auto& offset : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.02, -0.01, 0.03)}) {
    ModuleSpec spec;
    spec.parts.plate_offset_m = {offset.x(), offset.y(), offset.z()};
    const double r = module_geometry(spec).module_circumradius_m;
    for (int n = 1; n <= 6; ++n) {
      const AssemblyMass am = assembly_mass(spec, n);
      const double four_n = std::pow(4.0, n);
      const Eigen::Matrix3d closed = four_n * am.module.inertia_kgm2 +
                                     2.0 / 9.0 * am.module.mass_kg * r * r * four_n * (four_n - 1.0) *
                                         Eigen::Matrix3d::Identity();
      EXPECT_LT((am.total.inertia_kgm2 - closed).norm(), 1e-11 * closed.norm()) << "level " << n;
    }
  }
}

TEST(AssemblyMass, VertexMassesMoveTheCentreOfMass) {
  const ModuleSpec spec;
  const AssemblyMass bare = assembly_mass(spec, 2);
  // 2 kg hung at the top vertex of the top module (all digits 3): the assembly's apex.
  const VertexMass payload{ModuleId{15}, 3, 2.0};
  const AssemblyMass loaded = assembly_mass(spec, 2, std::span<const VertexMass>(&payload, 1));
  const double apex_z = 4.0 * module_geometry(spec).module_circumradius_m;
  const Eigen::Vector3d expected =
      (bare.total.mass_kg * bare.total.com_m + 2.0 * Eigen::Vector3d(0, 0, apex_z)) / (bare.total.mass_kg + 2.0);
  EXPECT_NEAR(loaded.total.mass_kg, bare.total.mass_kg + 2.0, 1e-12);
  EXPECT_LT((loaded.total.com_m - expected).norm(), 1e-13);
}

}  // namespace
}  // namespace ftasim::assembly
