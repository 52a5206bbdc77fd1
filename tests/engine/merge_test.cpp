// Tests of engine/merge: momentum, pose and ports of a merge, alone and through Bullet's own objects.
#include "engine/merge.h"

#include <algorithm>
#include <numbers>
#include <random>
#include <stdexcept>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/module_geometry.h"
#include "engine/bullet/physics_world.h"

#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

using assembly::ModuleId;

using testing::scenario_of_level;

std::vector<ModuleId> range(int first, int last) {  // first .. last inclusive
  std::vector<ModuleId> out;
  for (int m = first; m <= last; ++m) out.push_back(ModuleId{m});
  return out;
}

// One docking case: a (the group side) and b (arriving), each a group body of its own.
struct Case {
  std::string name;
  int target_level;
  int a_level, a_first;
  std::vector<ModuleId> a_modules;
  int b_level, b_first;
  std::vector<ModuleId> b_modules;
  std::size_t ports;
};

std::vector<Case> cases() {
  return {
      {"pair", 1, 1, 0, range(0, 0), 0, 1, range(1, 1), 1},
      {"fourth block", 1, 1, 0, range(0, 2), 0, 3, range(3, 3), 3},
      {"second group", 2, 1, 0, range(0, 3), 1, 4, range(4, 7), 1},
      {"third group", 2, 2, 0, range(0, 7), 1, 8, range(8, 11), 2},
      {"fourth group", 2, 2, 0, range(0, 11), 1, 12, range(12, 15), 3},
      {"module onto a group", 2, 1, 0, range(0, 3), 0, 4, range(4, 4), 1},
  };
}

struct Bodies {
  scenario::Scenario s;
  BodyModel a, b;
};

Bodies compile(const Case& c) {
  Bodies out{scenario_of_level(c.target_level), {}, {}};
  out.s.payloads = {{"box", 0.4, c.b_modules.back().value, 4}, {"cam", 0.25, c.a_modules.front().value, 2}};
  out.a = compile_group_body(out.s, c.a_level, c.a_first, c.a_modules);
  out.b = compile_group_body(out.s, c.b_level, c.b_first, c.b_modules);
  return out;
}

struct Random {
  std::mt19937_64 rng;
  explicit Random(std::uint64_t seed) : rng(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  Eigen::Vector3d vector(double half) { return Eigen::Vector3d(uniform(-half, half), uniform(-half, half), uniform(-half, half)); }
  Eigen::Quaterniond attitude() {
    std::normal_distribution<double> n;
    return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  }
  BodyState state() {
    BodyState s;
    s.com_W = Eigen::Vector3d(0, 0, 30) + vector(5.0);
    s.q_WB = attitude();
    s.velocity_W = vector(3.0);
    s.omega_W = vector(4.0);
    return s;
  }
};

// Momenta written out here, independently of merge.cpp.
Eigen::Vector3d P(const BodyModel& m, const BodyState& s) { return m.mass_kg() * s.velocity_W; }
Eigen::Vector3d L(const BodyModel& m, const BodyState& s) {
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  return s.com_W.cross(m.mass_kg() * s.velocity_W) + R * m.mass_G.inertia_kgm2 * R.transpose() * s.omega_W;
}

double rel(const Eigen::Vector3d& got, const Eigen::Vector3d& want) { return (got - want).norm() / want.norm(); }

Eigen::Vector3d module_centre_W(const BodyModel& m, const BodyState& s, ModuleId id) {
  const auto it = std::lower_bound(m.modules.begin(), m.modules.end(), id);
  return s.com_W + s.q_WB * m.module_centres_B[static_cast<std::size_t>(it - m.modules.begin())];
}

TEST(Merge, KeepsMomentumForRandomStates) {
  Random random(20240611);
  for (const Case& c : cases()) {
    const Bodies bodies = compile(c);
    for (int trial = 0; trial < 25; ++trial) {
      const BodyState sa = random.state(), sb = random.state();
      const MergeResult r = merge_bodies(bodies.s, bodies.a, sa, bodies.b, sb);
      const std::string what = fmt::format("{} trial {}", c.name, trial);
      const Eigen::Vector3d P0 = P(bodies.a, sa) + P(bodies.b, sb), L0 = L(bodies.a, sa) + L(bodies.b, sb);
      EXPECT_LT(rel(P(r.model, r.state), P0), 1e-12) << what;
      EXPECT_LT(rel(L(r.model, r.state), L0), 1e-12) << what;
      EXPECT_LT(rel(r.linear_momentum_before_kgm_s, P0), 1e-14) << what;
      EXPECT_LT(rel(r.angular_momentum_before_kgm2_s, L0), 1e-14) << what;
      EXPECT_LT(rel(r.linear_momentum_after_kgm_s, P0), 1e-12) << what;
      EXPECT_LT(rel(r.angular_momentum_after_kgm2_s, L0), 1e-12) << what;
      EXPECT_LT(r.state.q_WB.angularDistance(sa.q_WB), 1e-15) << what;
      // a's modules stay exactly where they were.
      for (const ModuleId m : bodies.a.modules)
        EXPECT_LT((module_centre_W(r.model, r.state, m) - module_centre_W(bodies.a, sa, m)).norm(), 1e-12) << what;
    }
  }
}

TEST(Merge, GroupIdsPortsAndPose) {
  Random random(7);
  for (const Case& c : cases()) {
    const Bodies bodies = compile(c);
    const BodyState sa = random.state();
    const BodyState sb = slot_state(bodies.s, bodies.a, sa, bodies.b);  // docked exactly, moving with a
    const MergeResult r = merge_bodies(bodies.s, bodies.a, sa, bodies.b, sb);
    const std::string what = c.name;
    // The smallest group holding both.
    EXPECT_EQ(r.model.level, c.target_level) << what;
    EXPECT_EQ(r.model.first_module, 0) << what;
    std::vector<ModuleId> all = c.a_modules;
    all.insert(all.end(), c.b_modules.begin(), c.b_modules.end());
    std::sort(all.begin(), all.end());
    EXPECT_EQ(r.model.modules, all) << what;
    std::vector<int> rotors, want_rotors;
    for (const auto& rotor : r.model.rotors) rotors.push_back(rotor.id.value);
    for (const BodyModel* m : {&bodies.a, &bodies.b})
      for (const auto& rotor : m->rotors) want_rotors.push_back(rotor.id.value);
    std::sort(want_rotors.begin(), want_rotors.end());
    EXPECT_EQ(rotors, want_rotors) << what;
    // In its slot already: no correction, every module of both stays put, the com is the composite's.
    EXPECT_LT(r.correction_m, 1e-12) << what;
    EXPECT_LT(r.correction_deg, 1e-9) << what;
    for (const BodyModel* m : {&bodies.a, &bodies.b})
      for (const ModuleId id : m->modules)
        EXPECT_LT((module_centre_W(r.model, r.state, id) - module_centre_W(*m, m == &bodies.a ? sa : sb, id)).norm(), 1e-12)
            << what;
    const Eigen::Vector3d com = (bodies.a.mass_kg() * sa.com_W + bodies.b.mass_kg() * sb.com_W) / r.model.mass_kg();
    EXPECT_LT((r.state.com_W - com).norm(), 1e-12) << what;
    EXPECT_NEAR(r.model.mass_kg(), bodies.a.mass_kg() + bodies.b.mass_kg(), 1e-13) << what;
    // Moving as one rigid body already: the merged body moves on as that body.
    EXPECT_LT((r.state.omega_W - sa.omega_W).norm(), 1e-11 * sa.omega_W.norm()) << what;
    const Eigen::Vector3d v = sa.velocity_W + sa.omega_W.cross(r.state.com_W - sa.com_W);
    EXPECT_LT((r.state.velocity_W - v).norm(), 1e-11 * v.norm()) << what;
    // The closed ports: one module on each side, at the same lattice point seen from both.
    ASSERT_EQ(r.closed_ports.size(), c.ports) << what;
    for (const assembly::Port& p : r.closed_ports) {
      const bool a_then_b = std::binary_search(bodies.a.modules.begin(), bodies.a.modules.end(), p.module_a);
      const ModuleId in_a = a_then_b ? p.module_a : p.module_b, in_b = a_then_b ? p.module_b : p.module_a;
      EXPECT_TRUE(std::binary_search(bodies.a.modules.begin(), bodies.a.modules.end(), in_a)) << what;
      EXPECT_TRUE(std::binary_search(bodies.b.modules.begin(), bodies.b.modules.end(), in_b)) << what;
      EXPECT_EQ(p.level, c.target_level) << what;
      EXPECT_EQ(p.group, 0) << what;
      const double unit_m = assembly::module_geometry(bodies.s.module).submodule_circumradius_m;
      const Eigen::Vector3d port_W = r.state.com_W + r.state.q_WB * (p.point.position(unit_m) - r.model.mass_G.com_m);
      const Eigen::Vector3d vertex_a = module_centre_W(r.model, r.state, p.module_a) +
                                       r.state.q_WB * (2.0 * unit_m * assembly::vertex_directions()[p.vertex_a]);
      EXPECT_LT((port_W - vertex_a).norm(), 1e-12) << what;
    }
  }
}

TEST(Merge, CompleteGroupsHaveTheAssemblysMassProperties) {
  Random random(11);
  for (const Case& c : cases()) {
    if (c.name != "fourth block" && c.name != "fourth group") continue;
    Bodies bodies = compile(c);
    bodies.s.payloads.clear();
    bodies.a = compile_group_body(bodies.s, c.a_level, c.a_first, c.a_modules);
    bodies.b = compile_group_body(bodies.s, c.b_level, c.b_first, c.b_modules);
    const MergeResult r = merge_bodies(bodies.s, bodies.a, random.state(), bodies.b, random.state());
    const assembly::AssemblyMass am = assembly::assembly_mass(bodies.s.module, c.target_level);
    EXPECT_NEAR(r.model.mass_kg(), am.total.mass_kg, 1e-12 * am.total.mass_kg) << c.name;
    EXPECT_LT((r.model.mass_G.com_m - am.total.com_m).norm(), 1e-13) << c.name;
    EXPECT_LT((r.model.mass_G.inertia_kgm2 - am.total.inertia_kgm2).norm(), 1e-12 * am.total.inertia_kgm2.norm()) << c.name;
  }
}

// b's G moved 3 mm off its slot and its attitude turned 0.3 deg from a's.
BodyState off_slot(const Bodies& bodies, const BodyState& sa, Random& random) {
  const BodyState slot = slot_state(bodies.s, bodies.a, sa, bodies.b);
  const Eigen::Vector3d slot_G = slot.com_W - slot.q_WB * bodies.b.mass_G.com_m;
  BodyState sb = random.state();
  sb.q_WB = sa.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * std::numbers::pi / 180.0, random.vector(1.0).normalized()));
  sb.com_W = slot_G + 0.003 * random.vector(1.0).normalized() + sb.q_WB * bodies.b.mass_G.com_m;
  return sb;
}

TEST(Merge, ReportsTheLatchCorrection) {
  Random random(3);
  for (const Case& c : cases()) {
    const Bodies bodies = compile(c);
    const BodyState sa = random.state();
    const BodyState sb = off_slot(bodies, sa, random);
    const MergeResult r = merge_bodies(bodies.s, bodies.a, sa, bodies.b, sb);
    EXPECT_NEAR(r.correction_m, 0.003, 1e-12) << c.name;
    EXPECT_NEAR(r.correction_deg, 0.3, 1e-9) << c.name;
    // b lands on its slot: its modules are where slot_state puts them.
    const BodyState slot = slot_state(bodies.s, bodies.a, sa, bodies.b);
    for (const ModuleId id : bodies.b.modules)
      EXPECT_LT((module_centre_W(r.model, r.state, id) - module_centre_W(bodies.b, slot, id)).norm(), 1e-12) << c.name;
  }
}

TEST(Merge, RejectsBodiesThatCannotLatch) {
  const scenario::Scenario s = scenario_of_level(2);
  const BodyModel m0 = compile_group_body(s, 0, 0, range(0, 0));
  const BodyModel m5 = compile_group_body(s, 0, 5, range(5, 5));
  const BodyModel g0 = compile_group_body(s, 1, 0, range(0, 3));
  EXPECT_THROW(merge_bodies(s, m0, {}, m5, {}), std::invalid_argument);  // no port joins 0 and 5
  EXPECT_THROW(merge_bodies(s, g0, {}, m0, {}), std::invalid_argument);  // module 0 twice
}

// Bullet's own view of a body's momenta: mass, com and inertia read back from its objects.
struct Momenta {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
};
Momenta bullet_momenta(const PhysicsWorld& world, int body) {
  const BulletMassReadback r = world.readback(body);
  const BodyState s = world.state(body);
  return {r.mass_kg * s.velocity_W, r.com_W.cross(r.mass_kg * s.velocity_W) + r.inertia_W_kgm2 * s.omega_W};
}

TEST(Merge, ThroughBulletKeepsMomentumAndReadsBackTheAssembly) {
  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    Random random(99);
    for (const Case& c : cases()) {
      const std::string what = fmt::format("{} {}", c.name, representation == scenario::Representation::Links ? "links" : "collapsed");
      Bodies bodies = compile(c);
      bodies.s.payloads.clear();  // so that complete groups are assembly/'s
      bodies.a = compile_group_body(bodies.s, c.a_level, c.a_first, c.a_modules);
      bodies.b = compile_group_body(bodies.s, c.b_level, c.b_first, c.b_modules);
      PhysicsWorld world(1e-3);
      const BodyState start_a = random.state();
      const int ia = world.add_body(bodies.a, start_a, representation);
      const int ib = world.add_body(bodies.b, off_slot(bodies, start_a, random), representation);
      world.set_pair_collision(ia, ib, false);
      world.step();  // let Bullet move them once: the states below are its own
      const BodyState sa = world.state(ia), sb = world.state(ib);
      const Momenta ma = bullet_momenta(world, ia), mb = bullet_momenta(world, ib);
      const Eigen::Vector3d P0 = ma.linear + mb.linear, L0 = ma.angular + mb.angular;

      const MergeResult r = merge_bodies(bodies.s, bodies.a, sa, bodies.b, sb);
      EXPECT_LT(r.correction_m, 0.003 + 0.02) << what;  // 3 mm, and one step of their differing velocities
      world.remove_body(ia);
      world.remove_body(ib);
      const int merged = world.add_body(r.model, r.state, representation);
      EXPECT_EQ(world.counts().bodies_live, 1) << what;
      const Momenta m = bullet_momenta(world, merged);
      EXPECT_LT(rel(m.linear, P0), 1e-9) << what;
      EXPECT_LT(rel(m.angular, L0), 1e-9) << what;

      const BulletMassReadback back = world.readback(merged);
      EXPECT_EQ(back.collider_children, static_cast<int>(r.model.modules.size())) << what;
      EXPECT_LT((back.com_W - r.state.com_W).norm(), 1e-12) << what;
      if (r.model.modules.size() == static_cast<std::size_t>(assembly::modules_in_level(c.target_level))) {
        const assembly::AssemblyMass am = assembly::assembly_mass(bodies.s.module, c.target_level);
        const Eigen::Matrix3d R = r.state.q_WB.toRotationMatrix();
        const Eigen::Matrix3d I = R * am.total.inertia_kgm2 * R.transpose();
        EXPECT_NEAR(back.mass_kg, am.total.mass_kg, 1e-9 * am.total.mass_kg) << what;
        EXPECT_LT((back.inertia_W_kgm2 - I).norm(), 1e-9 * I.norm()) << what;
        // The com sits where assembly/ puts it relative to the group's geometric centre, which is
        // where a's modules put it.
        const Eigen::Vector3d G_W = r.state.com_W - r.state.q_WB * r.model.mass_G.com_m;
        EXPECT_LT((back.com_W - (G_W + R * am.total.com_m)).norm(), 1e-9) << what;
      }
      // And it flies on: only gravity changes the com velocity (to rounding with the base at the
      // com; a links body's com velocity, read through its base off the com, carries Bullet's
      // first-order integration error of the spin, some 1e-4 m/s here).
      for (int i = 0; i < 10; ++i) world.step();
      EXPECT_LT((world.state(merged).velocity_W - r.state.velocity_W - Eigen::Vector3d(0, 0, -9.80665e-2)).norm(),
                representation == scenario::Representation::Links ? 2e-3 : 1e-12)
          << what;
    }
  }
}

}  // namespace
}  // namespace ftasim::engine
