// Tests of assembly/module_parts: the parts of PHYSICS.md 1b, their total and the module's centre of mass.
#include "assembly/module_parts.h"

#include <cctype>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "assembly/module_geometry.h"

namespace ftasim::assembly {
namespace {

// Parts are named "<kind>" or "<kind> <number>".
std::map<std::string, int> count_by_kind(const std::vector<Part>& parts) {
  std::map<std::string, int> kinds;
  for (const auto& p : parts) {
    const auto space = p.name.find_last_of(' ');
    const bool numbered = space != std::string::npos && std::isdigit(static_cast<unsigned char>(p.name[space + 1]));
    ++kinds[numbered ? p.name.substr(0, space) : p.name];
  }
  return kinds;
}

TEST(ModuleParts, MassesSumToTheTetracopter) {
  const ModuleSpec spec;
  EXPECT_NEAR(module_mass_properties(spec, false).mass_kg, 0.740, 1e-12);
  EXPECT_NEAR(module_mass_properties(spec, true).mass_kg, 0.775, 1e-12);
}

TEST(ModuleParts, PartsAreTheOnesTheSpecificationLists) {
  const auto kinds = count_by_kind(module_parts(ModuleSpec{}, true));
  EXPECT_EQ(kinds.at("motor"), 4);
  EXPECT_EQ(kinds.at("propeller"), 4);
  EXPECT_EQ(kinds.at("esc"), 4);
  EXPECT_EQ(kinds.at("arm mount"), 4);
  EXPECT_EQ(kinds.at("tube"), 24);
  EXPECT_EQ(kinds.at("connector"), 10);
  EXPECT_EQ(kinds.at("latch"), 4);
  EXPECT_EQ(kinds.at("battery"), 1);
}

TEST(ModuleParts, TubesAreTheSubmoduleEdges) {
  const ModuleSpec spec;
  for (const auto& p : module_parts(spec, false)) {
    if (p.name.rfind("tube", 0) != 0) continue;
    // A thin rod of length L and mass m has m L^2 / 12 about each perpendicular axis: trace m L^2 / 6.
    const double length = std::sqrt(6.0 * p.body.inertia_kgm2.trace() / p.body.mass_kg);
    EXPECT_NEAR(length, spec.geometry.submodule_edge_m, 1e-12) << p.name;
  }
}

TEST(ModuleParts, CentreOfMassFromTheRotorMassesAlone) {
  // Tubes, connectors and latches are symmetric about the centroid and the plate sits on it, so
  // only the 66 g at each rotor moves the centre of mass: three at the lower plane z0, one h higher.
  const ModuleSpec spec;
  const ModuleGeometry g = module_geometry(spec);
  const double z0 = -g.submodule_circumradius_m / 3.0;
  const double per_rotor = 0.032 + 0.004 + 0.008 + 0.022;
  const double expected_z = per_rotor * (4.0 * z0 + 0.1688) / 0.740;
  const MassProperties mp = module_mass_properties(spec, false);
  EXPECT_NEAR(mp.com_m.z(), expected_z, 1e-14);
  EXPECT_NEAR(mp.com_m.x(), 0.0, 1e-15);
  EXPECT_NEAR(mp.com_m.y(), 0.0, 1e-15);
}

TEST(ModuleParts, PlateOffsetMovesTheCentreOfMass) {
  ModuleSpec spec;
  const MassProperties centred = module_mass_properties(spec, false);
  spec.parts.plate_offset_m = {0.01, -0.02, 0.015};
  const MassProperties moved = module_mass_properties(spec, false);
  const double plate_kg = 0.220 + 0.040 + 0.030;
  const Eigen::Vector3d shift = plate_kg / 0.740 * Eigen::Vector3d(0.01, -0.02, 0.015);
  EXPECT_LT((moved.com_m - centred.com_m - shift).norm(), 1e-14);
}

TEST(ModuleParts, InertiaIsSymmetricPositiveAndOfTheRightSize) {
  const MassProperties mp = module_mass_properties(ModuleSpec{}, false);
  EXPECT_LT((mp.inertia_kgm2 - mp.inertia_kgm2.transpose()).norm(), 1e-18);
  const Eigen::Vector3d d = mp.inertia_kgm2.diagonal();
  // Triangle inequality of principal moments holds for any real body.
  EXPECT_LE(d.x(), d.y() + d.z());
  EXPECT_LE(d.z(), d.x() + d.y());
  // Bounds: no more than the whole mass at the module's circumradius, no less than the rotor
  // masses at the rotor radius about z.
  const ModuleGeometry g = module_geometry(ModuleSpec{});
  EXPECT_LT(d.maxCoeff(), 0.740 * g.module_circumradius_m * g.module_circumradius_m);
  EXPECT_GT(d.z(), 3 * 0.066 * 0.1304 * 0.1304);
}

}  // namespace
}  // namespace ftasim::assembly
