// Tests of engine/body_model: complete and partial group bodies against assembly/ and brute-force sums.
#include "engine/body_model.h"

#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/module_parts.h"
#include "assembly/rotor_set.h"

#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

using assembly::ModuleId;

using testing::scenario_of_level;

std::vector<ModuleId> ids(std::initializer_list<int> v) {
  std::vector<ModuleId> out;
  for (int m : v) out.push_back(ModuleId{m});
  return out;
}

std::vector<ModuleId> whole_group(int level, int first) {
  std::vector<ModuleId> out;
  for (std::int64_t i = 0; i < assembly::modules_in_level(level); ++i) out.push_back(ModuleId{first + static_cast<int>(i)});
  return out;
}

double rel(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) { return (got - want).norm() / want.norm(); }

// compile_body as it was before partial bodies existed (complete groups only): the reference
// that the generalisation must reproduce bit for bit.
BodyModel legacy_compile_body(const scenario::Scenario& scenario, const scenario::InitialBody& body) {
  BodyModel b;
  b.level = body.level;
  b.first_module = body.first_module;
  assembly::ModuleSpec spec = scenario.module;
  spec.latch.mode = assembly::latch_on(spec.latch, scenario.assembly.level) ? assembly::LatchMode::On
                                                                            : assembly::LatchMode::Off;
  std::vector<assembly::VertexMass> payloads;
  const std::int64_t count = assembly::modules_in_level(body.level);
  for (const auto& p : scenario.payloads) {
    const int local = p.module - body.first_module;
    if (local >= 0 && local < count) payloads.push_back({ModuleId{local}, p.vertex - 1, p.mass_kg});
  }
  const assembly::AssemblyMass am = assembly::assembly_mass(spec, body.level, payloads);
  b.mass_G = am.total;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.mass_G.inertia_kgm2);
  b.principal_moments_kgm2 = eig.eigenvalues();
  b.principal_axes_B = eig.eigenvectors();
  if (b.principal_axes_B.determinant() < 0) b.principal_axes_B.col(2) *= -1.0;
  const assembly::ModuleGeometry geometry = assembly::module_geometry(spec);
  const double unit_m = geometry.submodule_circumradius_m;
  b.module_circumradius_m = geometry.module_circumradius_m;
  for (std::int64_t m = 0; m < count; ++m) {
    const ModuleId local{static_cast<std::int32_t>(m)};
    b.modules.push_back(ModuleId{body.first_module + local.value});
    b.module_centres_B.push_back(assembly::module_centre_lattice(local, body.level).position(unit_m) - b.mass_G.com_m);
  }
  const assembly::MassProperties module = assembly::module_mass_properties(spec, assembly::latch_on(spec.latch, 0));
  for (std::int64_t m = 0; m < count; ++m) {
    const Eigen::Vector3d centre = b.module_centres_B[static_cast<std::size_t>(m)];
    std::vector<assembly::MassProperties> parts{assembly::translated(module, centre)};
    for (const auto& p : payloads)
      if (p.module.value == m) parts.push_back(assembly::point_mass(p.mass_kg, centre + geometry.vertices_B[p.vertex]));
    b.module_mass_B.push_back(assembly::combine(parts));
  }
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(count));
  for (const auto& port : assembly::assembly_ports(body.level)) {
    neighbours[port.module_a.value].push_back(port.module_b.value);
    neighbours[port.module_b.value].push_back(port.module_a.value);
  }
  b.tree_parent.assign(static_cast<std::size_t>(count), -2);
  b.tree_parent[0] = -1;
  b.tree_order = {0};
  for (std::size_t head = 0; head < b.tree_order.size(); ++head)
    for (const int n : neighbours[b.tree_order[head]])
      if (b.tree_parent[n] == -2) {
        b.tree_parent[n] = b.tree_order[head];
        b.tree_order.push_back(n);
      }
  for (auto r : assembly::assembly_rotors(spec, body.level)) {
    r.id = assembly::RotorId{r.id.value + 4 * body.first_module};
    b.rotors.push_back(r);
  }
  return b;
}

void expect_identical(const BodyModel& got, const BodyModel& want, const std::string& what) {
  EXPECT_EQ(got.level, want.level) << what;
  EXPECT_EQ(got.first_module, want.first_module) << what;
  EXPECT_EQ(got.modules, want.modules) << what;
  EXPECT_EQ(got.mass_G.mass_kg, want.mass_G.mass_kg) << what;
  EXPECT_EQ(got.mass_G.com_m, want.mass_G.com_m) << what;
  EXPECT_EQ(got.mass_G.inertia_kgm2, want.mass_G.inertia_kgm2) << what;
  EXPECT_EQ(got.principal_axes_B, want.principal_axes_B) << what;
  EXPECT_EQ(got.principal_moments_kgm2, want.principal_moments_kgm2) << what;
  EXPECT_EQ(got.module_centres_B, want.module_centres_B) << what;
  ASSERT_EQ(got.module_mass_B.size(), want.module_mass_B.size()) << what;
  for (std::size_t i = 0; i < got.module_mass_B.size(); ++i) {
    EXPECT_EQ(got.module_mass_B[i].mass_kg, want.module_mass_B[i].mass_kg) << what << " module " << i;
    EXPECT_EQ(got.module_mass_B[i].com_m, want.module_mass_B[i].com_m) << what << " module " << i;
    EXPECT_EQ(got.module_mass_B[i].inertia_kgm2, want.module_mass_B[i].inertia_kgm2) << what << " module " << i;
  }
  EXPECT_EQ(got.tree_parent, want.tree_parent) << what;
  EXPECT_EQ(got.tree_order, want.tree_order) << what;
  EXPECT_EQ(got.module_circumradius_m, want.module_circumradius_m) << what;
  ASSERT_EQ(got.rotors.size(), want.rotors.size()) << what;
  for (std::size_t i = 0; i < got.rotors.size(); ++i) {
    EXPECT_EQ(got.rotors[i].id, want.rotors[i].id) << what << " rotor " << i;
    EXPECT_EQ(got.rotors[i].pos_m, want.rotors[i].pos_m) << what << " rotor " << i;
    EXPECT_EQ(got.rotors[i].axis, want.rotors[i].axis) << what << " rotor " << i;
    EXPECT_EQ(got.rotors[i].spin, want.rotors[i].spin) << what << " rotor " << i;
    EXPECT_EQ(got.rotors[i].efficiency, want.rotors[i].efficiency) << what << " rotor " << i;
  }
}

TEST(BodyModel, CompleteGroupEqualsAssemblyMass) {
  for (int level = 0; level <= 3; ++level) {
    const scenario::Scenario s = scenario_of_level(level);
    const BodyModel b = compile_group_body(s, level, 0, whole_group(level, 0));
    const assembly::AssemblyMass am = assembly::assembly_mass(s.module, level);
    const std::string what = fmt::format("level {}", level);
    EXPECT_NEAR(b.mass_kg(), am.total.mass_kg, 1e-12 * am.total.mass_kg) << what;
    EXPECT_LE((b.mass_G.com_m - am.total.com_m).norm(), 1e-12 * assembly::module_geometry(s.module).module_edge_m) << what;
    EXPECT_LE(rel(b.mass_G.inertia_kgm2, am.total.inertia_kgm2), 1e-12) << what;
    EXPECT_EQ(b.modules.size(), static_cast<std::size_t>(am.modules)) << what;
    EXPECT_EQ(b.rotors.size(), static_cast<std::size_t>(4 * am.modules)) << what;
  }
}

TEST(BodyModel, CompleteGroupIsTheOldCompileBodyExactly) {
  // Whole assemblies, and sub-groups of a level-2 target (latch hardware on) with payloads on them.
  for (int level = 0; level <= 3; ++level) {
    scenario::Scenario s = scenario_of_level(level);
    s.payloads = {{"box", 1.5, static_cast<int>(assembly::modules_in_level(level)) - 1, 4}, {"cam", 0.2, 0, 1}};
    const BodyModel got = compile_body(s, s.initial[0]);
    expect_identical(got, legacy_compile_body(s, s.initial[0]), fmt::format("level {}", level));
    expect_identical(compile_group_body(s, level, 0, whole_group(level, 0)), got, fmt::format("group level {}", level));
  }
  scenario::Scenario s = scenario_of_level(2);
  s.payloads = {{"box", 0.7, 6, 2}, {"cam", 0.2, 12, 4}};
  for (const auto& [level, first] : {std::pair{1, 4}, std::pair{1, 12}, std::pair{0, 6}, std::pair{0, 9}}) {
    scenario::InitialBody init;
    init.level = level;
    init.first_module = first;
    expect_identical(compile_body(s, init), legacy_compile_body(s, init), fmt::format("level {} at {}", level, first));
  }
}

TEST(BodyModel, PairOfALevelOneGroup) {
  const scenario::Scenario s = scenario_of_level(1);
  const BodyModel b = compile_group_body(s, 1, 0, ids({0, 1}));
  assembly::ModuleSpec spec = s.module;
  spec.latch.mode = assembly::LatchMode::On;
  const assembly::MassProperties module = assembly::module_mass_properties(spec, true);
  const double unit_m = assembly::module_geometry(spec).submodule_circumradius_m;
  const Eigen::Vector3d c0 = assembly::module_centre_lattice(ModuleId{0}, 1).position(unit_m);
  const Eigen::Vector3d c1 = assembly::module_centre_lattice(ModuleId{1}, 1).position(unit_m);
  EXPECT_NEAR(b.mass_kg(), 2 * module.mass_kg, 1e-15);
  // Two identical modules: the com is midway between their own coms, on the segment joining them.
  const Eigen::Vector3d com0 = c0 + module.com_m, com1 = c1 + module.com_m;
  EXPECT_LT((b.mass_G.com_m - 0.5 * (com0 + com1)).norm(), 1e-15);
  const Eigen::Vector3d along = (b.mass_G.com_m - com0).cross(com1 - com0);
  EXPECT_LT(along.norm(), 1e-15);
  // Brute force: each module's own inertia moved to the body's com.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& com : {com0, com1}) {
    const Eigen::Vector3d d = com - b.mass_G.com_m;
    inertia += module.inertia_kgm2 + module.mass_kg * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  EXPECT_LE(rel(b.mass_G.inertia_kgm2, inertia), 1e-12);
  // G stays the group's centre: the modules sit at their lattice slots.
  ASSERT_EQ(b.module_centres_B.size(), 2u);
  EXPECT_LT((b.module_centres_B[0] + b.mass_G.com_m - c0).norm(), 1e-15);
  EXPECT_LT((b.module_centres_B[1] + b.mass_G.com_m - c1).norm(), 1e-15);
  EXPECT_EQ(b.level, 1);
  EXPECT_EQ(b.first_module, 0);
  EXPECT_EQ(b.tree_parent, (std::vector<int>{-1, 0}));
  EXPECT_EQ(b.tree_order, (std::vector<int>{0, 1}));
  ASSERT_EQ(b.rotors.size(), 8u);
  for (int j = 0; j < 8; ++j) EXPECT_EQ(b.rotors[j].id.value, j);
  // The principal frame diagonalises the inertia.
  const Eigen::Matrix3d D = b.principal_axes_B.transpose() * b.mass_G.inertia_kgm2 * b.principal_axes_B;
  EXPECT_LT((D - Eigen::Matrix3d(b.principal_moments_kgm2.asDiagonal())).norm(), 1e-12 * D.norm());
  EXPECT_NEAR(b.principal_axes_B.determinant(), 1.0, 1e-12);
}

TEST(BodyModel, PartialGroupKeepsGlobalIdsPayloadsAndLatchTree) {
  scenario::Scenario s = scenario_of_level(2);
  s.payloads = {{"on 5", 0.5, 5, 4}, {"on 9, absent", 0.9, 9, 4}};
  // Groups 0 and 1 of the level-2 assembly in part: 1-4 is the port between them.
  const BodyModel b = compile_group_body(s, 2, 0, ids({0, 1, 4, 5}));
  assembly::ModuleSpec spec = s.module;
  spec.latch.mode = assembly::LatchMode::On;
  const double m0 = assembly::module_mass_properties(spec, true).mass_kg;
  EXPECT_NEAR(b.mass_kg(), 4 * m0 + 0.5, 1e-14);
  EXPECT_NEAR(b.module_mass_B[3].mass_kg, m0 + 0.5, 1e-15);
  EXPECT_EQ(b.tree_order.size(), 4u);
  EXPECT_EQ(b.tree_parent[0], -1);
  EXPECT_EQ(b.tree_parent[2], 1);  // module 4 hangs on module 1 (the port), not on 0
  std::vector<int> rotor_ids;
  for (const auto& r : b.rotors) rotor_ids.push_back(r.id.value);
  EXPECT_EQ(rotor_ids, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23}));
  // The same modules as a complete level-2 group's, at the same places relative to G.
  const BodyModel whole = compile_group_body(s, 2, 0, whole_group(2, 0));
  for (int i : {0, 1, 4, 5}) {
    const std::size_t k = static_cast<std::size_t>(i == 4 ? 2 : i == 5 ? 3 : i);
    EXPECT_LT((b.module_centres_B[k] + b.mass_G.com_m - whole.module_centres_B[i] - whole.mass_G.com_m).norm(), 1e-15);
    for (int r = 0; r < 4; ++r)
      EXPECT_EQ(b.rotors[4 * k + r].pos_m, whole.rotors[static_cast<std::size_t>(4 * i + r)].pos_m);
  }
  // A sub-group in a later group of the fractal keeps global ids.
  const BodyModel later = compile_group_body(s, 1, 8, ids({9, 11}));
  EXPECT_EQ(later.modules, ids({9, 11}));
  EXPECT_EQ(later.rotors.front().id.value, 36);
  EXPECT_NEAR(later.mass_kg(), 2 * m0 + 0.9, 1e-14);
}

TEST(BodyModel, RejectsBadSubsets) {
  const scenario::Scenario s = scenario_of_level(2);
  EXPECT_THROW(compile_group_body(s, 2, 0, ids({0, 5})), std::invalid_argument);  // no port joins them
  EXPECT_THROW(compile_group_body(s, 2, 0, ids({0, 1, 2, 3, 5})), std::invalid_argument);
  EXPECT_THROW(compile_group_body(s, 2, 0, {}), std::invalid_argument);
  EXPECT_THROW(compile_group_body(s, 1, 0, ids({0, 4})), std::invalid_argument);   // 4 is outside
  EXPECT_THROW(compile_group_body(s, 1, 2, ids({2, 3})), std::invalid_argument);   // not aligned
  EXPECT_THROW(compile_group_body(s, 1, 0, ids({1, 0})), std::invalid_argument);   // not increasing
  EXPECT_THROW(compile_group_body(s, 1, 0, ids({1, 1})), std::invalid_argument);   // repeated
  EXPECT_NO_THROW(compile_group_body(s, 2, 0, ids({1, 4})));
  EXPECT_NO_THROW(compile_group_body(s, 2, 0, ids({11, 14})));
}

}  // namespace
}  // namespace ftasim::engine
