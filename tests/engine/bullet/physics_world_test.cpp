// Tests of engine/bullet/physics_world: free fall, torque-free rotation, Bullet's mass properties against assembly/, removal and pair filtering, the per-step structure changes.
#include "engine/bullet/physics_world.h"

#include <cmath>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/module_geometry.h"

#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;

using testing::scenario_of_level;

TEST(PhysicsWorld, FreeFallFollowsTheIntegrator) {
  const double dt = 1e-3;
  PhysicsWorld world(dt);
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  BodyState start;
  start.com_W = Eigen::Vector3d(0, 0, 100.0);
  const int b = world.add_body(body, start);
  const int n = 1000;
  for (int i = 0; i < n; ++i) world.step();
  const double t = n * dt;
  const double z = world.state(b).com_W.z();
  // Semi-implicit Euler: z_n = z_0 - g dt^2 n (n + 1) / 2, which is -g t^2 / 2 to within g dt t / 2.
  EXPECT_NEAR(z, 100.0 - kG * dt * dt * n * (n + 1) / 2.0, 1e-9);
  EXPECT_NEAR(z, 100.0 - kG * t * t / 2.0, kG * dt * t / 2.0 + 1e-9);
  EXPECT_NEAR(world.state(b).velocity_W.z(), -kG * t, 1e-9);
}

TEST(PhysicsWorld, MassPropertiesReadBackEqualAssembly) {
  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    for (int level = 0; level <= 3; ++level) {
      PhysicsWorld world(1e-3);
      scenario::Scenario s = scenario_of_level(level);
      s.payloads = {{"box", 1.5, (1 << (2 * level)) - 1, 4}};  // on the top module's apex
      const BodyModel body = compile_body(s, s.initial[0]);
      BodyState start;
      start.com_W = Eigen::Vector3d(0.3, -0.2, 50.0);
      start.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
      const int b = world.add_body(body, start, representation);
      const BulletMassReadback r = world.readback(b);
      const assembly::VertexMass payload{assembly::ModuleId{(1 << (2 * level)) - 1}, 3, 1.5};
      const assembly::AssemblyMass am = assembly::assembly_mass(s.module, level, std::span(&payload, 1));
      const std::string what = fmt::format("level {} {}", level, representation == scenario::Representation::Links ? "links" : "collapsed");
      EXPECT_NEAR(r.mass_kg, am.total.mass_kg, 1e-12 * am.total.mass_kg) << what;
      // Bullet's inertia, turned into world axes, is assembly/'s tensor turned by the attitude.
      const Eigen::Matrix3d R = start.q_WB.toRotationMatrix();
      const Eigen::Matrix3d expected = R * am.total.inertia_kgm2 * R.transpose();
      EXPECT_LT((r.inertia_W_kgm2 - expected).norm(), 1e-9 * expected.norm()) << what;
      EXPECT_LT((r.com_W - start.com_W).norm(), 1e-12) << what;
      EXPECT_EQ(r.collider_children, 1 << (2 * level)) << what;
      EXPECT_EQ(r.links, representation == scenario::Representation::Links ? (1 << (2 * level)) - 1 : 0) << what;
      // The body's state read back is the one it was given.
      const BodyState back = world.state(b);
      EXPECT_LT((back.com_W - start.com_W).norm(), 1e-12) << what;
      EXPECT_LT(back.q_WB.angularDistance(start.q_WB), 1e-12) << what;
    }
  }
}

struct SpinDrift {
  double momentum_rel = 0;
  double energy_rel = 0;
};

// A torque-free body spinning near its major principal axis for `seconds`.
SpinDrift spin(double dt, double seconds) {
  PhysicsWorld world(dt);
  const scenario::Scenario s = scenario_of_level(1);
  const BodyModel body = compile_body(s, s.initial[0]);
  BodyState start;
  start.com_W = Eigen::Vector3d(0, 0, 1000.0);
  start.omega_W = Eigen::Vector3d(0.2, 0.1, 2.0);
  const int b = world.add_body(body, start);
  const auto momentum = [&] {
    const BodyState st = world.state(b);
    return Eigen::Vector3d(world.readback(b).inertia_W_kgm2 * st.omega_W);
  };
  const auto energy = [&] {
    const BodyState st = world.state(b);
    return 0.5 * st.omega_W.dot(world.readback(b).inertia_W_kgm2 * st.omega_W);
  };
  const Eigen::Vector3d L0 = momentum();
  const double E0 = energy();
  // Gravity acts at the com and leaves rotation alone; the fall only moves it.
  for (int i = 0; i < std::lround(seconds / dt); ++i) world.step();
  return SpinDrift{(momentum() - L0).norm() / L0.norm(), std::abs(energy() - E0) / E0};
}

TEST(PhysicsWorld, TorqueFreeSpinKeepsMomentumAndEnergy) {
  // Bullet adds omega x I omega explicitly, a first-order term: the drift over a fixed time
  // scales with dt. PITFALLS.md saw 5e-3 relative in energy at 2.2 rad/s over 10 s at 1 kHz; here
  // 2 rad/s for 4 s.
  const SpinDrift fine = spin(5e-4, 4.0), coarse = spin(1e-3, 4.0);
  EXPECT_LT(coarse.momentum_rel, 1e-2);
  EXPECT_LT(coarse.energy_rel, 1e-2);
  // Halving the step halves the drift (first order), within a margin.
  EXPECT_LT(fine.momentum_rel, 0.7 * coarse.momentum_rel);
  EXPECT_LT(fine.energy_rel, 0.7 * coarse.energy_rel);
}

// The first two `level`-groups of a (level+1)-assembly (two free modules at level 0, modules
// 0..3 and 4..7 at level 1) pushed 10 % closer than their slots: their tetrahedra overlap by
// centimetres.
struct OverlappingPair {
  scenario::Scenario s;
  BodyModel a, b;
  BodyState start_a, start_b;
  explicit OverlappingPair(int level) : s(scenario_of_level(level + 1)) {
    scenario::InitialBody ia, ib;
    ia.level = ib.level = level;
    ib.first_module = 1 << (2 * level);
    a = compile_body(s, ia);
    b = compile_body(s, ib);
    const double unit_m = assembly::module_geometry(s.module).submodule_circumradius_m;
    // Group d of a (level+1)-assembly is translated by 2^level r p_d, r = 2 r_a.
    const Eigen::Vector3d slot =
        (2 << level) * unit_m * (assembly::vertex_directions()[1] - assembly::vertex_directions()[0]);
    start_a.com_W = Eigen::Vector3d(0, 0, 20.0) + a.mass_G.com_m;
    start_b.com_W = Eigen::Vector3d(0, 0, 20.0) + 0.9 * slot + b.mass_G.com_m;
  }
};

TEST(PhysicsWorld, PairCollisionCanBeSwitchedOffAndOn) {
  for (const auto& [level, representation] : {std::pair{0, scenario::Representation::Collapsed},
                                              std::pair{1, scenario::Representation::Collapsed},
                                              std::pair{1, scenario::Representation::Links}}) {
    const std::string what =
        fmt::format("level {} {}", level, representation == scenario::Representation::Links ? "links" : "collapsed");
    const OverlappingPair p(level);
    {  // Allowed: they touch and push each other apart.
      PhysicsWorld world(1e-3);
      const int a = world.add_body(p.a, p.start_a, representation);
      const int b = world.add_body(p.b, p.start_b, representation);
      world.step();
      EXPECT_TRUE(world.touches(a, b)) << what;
      EXPECT_TRUE(world.touches(b, a)) << what;
      EXPECT_GT(world.state(b).velocity_W.head<2>().norm(), 1e-3) << what;
    }
    PhysicsWorld world(1e-3);
    const int a = world.add_body(p.a, p.start_a, representation);
    const int b = world.add_body(p.b, p.start_b, representation);
    world.set_pair_collision(a, b, false);
    for (int i = 0; i < 20; ++i) world.step();
    // Off: both fall freely, exactly as alone.
    EXPECT_FALSE(world.touches(a, b)) << what;
    for (const int body : {a, b}) {  // links: the base is off the com, rounding only
      EXPECT_LT(world.state(body).velocity_W.head<2>().norm(), 1e-15) << what;
      EXPECT_LT(world.state(body).omega_W.norm(), 1e-15) << what;
    }
    // On again while they overlap: found at the next step, although neither moved far.
    world.set_pair_collision(b, a, true);
    world.step();
    EXPECT_TRUE(world.touches(a, b)) << what;
    EXPECT_GT(world.state(b).velocity_W.head<2>().norm(), 1e-3) << what;
    // Off in contact: the contacts go at once.
    world.set_pair_collision(a, b, false);
    EXPECT_FALSE(world.touches(a, b)) << what;
    const Eigen::Vector3d v = world.state(b).velocity_W;
    world.step();
    EXPECT_FALSE(world.touches(a, b)) << what;
    // No push any more: the horizontal com velocity stays (exactly for one base at the com; a
    // spinning links body's com velocity, read through its base, carries Bullet's first-order
    // integration error, about 1e-4 m/s here, against the 2 m/s pushes above).
    EXPECT_LT((world.state(b).velocity_W - v).head<2>().norm(),
              representation == scenario::Representation::Links ? 1e-3 : 1e-15) << what;
  }
}

// Three bodies, one removed part-way, against a world where it never was.
TEST(PhysicsWorld, RemovedBodyLeavesTheOthersAsIfItNeverExisted) {
  const scenario::Scenario s2 = scenario_of_level(1);
  const scenario::Scenario s0 = scenario_of_level(0);
  const BodyModel group = compile_body(s2, s2.initial[0]);
  const BodyModel module = compile_body(s0, s0.initial[0]);
  BodyState high, landing, resting;
  high.com_W = Eigen::Vector3d(0, 0, 50.0);
  high.omega_W = Eigen::Vector3d(0.3, -0.2, 1.0);
  landing.com_W = Eigen::Vector3d(-20, 0, 0.4);
  resting.com_W = Eigen::Vector3d(20, 0, 0.35);  // the level-1 group near the ground: it has ground pairs
  resting.omega_W = Eigen::Vector3d(0, 0, 0.5);

  for (const auto representation : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    const std::string what = representation == scenario::Representation::Links ? "links" : "collapsed";
    PhysicsWorld with(1e-3), without(1e-3);
    const int a = with.add_body(module, high, representation);
    const int gone = with.add_body(group, resting, representation);
    const int c = with.add_body(group, landing, representation);
    const int a2 = without.add_body(module, high, representation);
    const int c2 = without.add_body(group, landing, representation);
    const WorldCounts full = with.counts();
    EXPECT_EQ(full.bodies_live, 3) << what;
    EXPECT_EQ(full.collision_objects, 1 + 1 + 2 * (representation == scenario::Representation::Links ? 4 : 1)) << what;
    for (int i = 0; i < 300; ++i) {
      with.step();
      without.step();
    }
    EXPECT_TRUE(with.touches_ground(gone)) << what;
    EXPECT_GT(with.counts().overlapping_pairs, without.counts().overlapping_pairs) << what;
    with.remove_body(gone);
    EXPECT_TRUE(with.removed(gone)) << what;
    EXPECT_FALSE(with.removed(c)) << what;
    EXPECT_EQ(with.bodies_added(), 3) << what;
    // Nothing of it is left in the broadphase: the same objects and pairs as the world without it.
    const WorldCounts after = with.counts(), ref = without.counts();
    EXPECT_EQ(after.bodies_live, 2) << what;
    EXPECT_EQ(after.collision_objects, ref.collision_objects) << what;
    EXPECT_EQ(after.overlapping_pairs, ref.overlapping_pairs) << what;
    EXPECT_EQ(after.multibody_constraints, 0) << what;
    for (int i = 0; i < 700; ++i) {
      with.step();
      without.step();
    }
    EXPECT_TRUE(with.touches_ground(c)) << what;  // landed: contacts solved with the removed body's gone
    for (const auto& [x, y] : {std::pair{a, a2}, std::pair{c, c2}}) {
      // Bit for bit, except for a links body in contact: Bullet removes manifolds by swapping
      // the last one into the hole, so the removal reorders the other bodies' contacts, and
      // PGS (10 iterations) is order dependent at the solver's tolerance. One compound collider
      // has one manifold with the ground, which no reordering touches.
      const double tol = x == c && representation == scenario::Representation::Links ? 1e-5 : 1e-12;
      const BodyState sx = with.state(x), sy = without.state(y);
      EXPECT_LT((sx.com_W - sy.com_W).norm(), tol) << what << " body " << x;
      EXPECT_LT(sx.q_WB.angularDistance(sy.q_WB), tol) << what << " body " << x;
      EXPECT_LT((sx.velocity_W - sy.velocity_W).norm(), tol) << what << " body " << x;
      EXPECT_LT((sx.omega_W - sy.omega_W).norm(), tol) << what << " body " << x;
    }
    // A body added later gets a new index; the old ones keep theirs.
    const int d = with.add_body(module, high, representation);
    EXPECT_EQ(d, 3) << what;
    EXPECT_EQ(with.counts().bodies_live, 3) << what;
  }
}

}  // namespace
}  // namespace ftasim::engine

namespace ftasim::engine {
namespace {

TEST(PhysicsWorld, LastStepChangesReportWhereTheStructureGrew) {
  // A Tetracopter dropped from 1 m onto the ground: the first step is the new body's, the ground
  // pair and its manifold appear as it nears the ground (the manifold's step and the one after
  // it), contact rows peak as it settles, and once it rests nothing changes.
  PhysicsWorld world(1e-3);
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  BodyState start;
  start.com_W = Eigen::Vector3d(0, 0, 1.0);
  world.add_body(body, start);
  EXPECT_FALSE(world.last_step_changes().any());  // before the first step
  world.step();
  EXPECT_EQ(world.last_step_changes().bodies_or_pulls_added, 1);
  EXPECT_EQ(world.last_step_changes().pairs_made, 0);  // 1 m up: its box is clear of the ground's
  int pairs = 0, manifolds = 0, after_manifold = 0, peaks = 0, changed_steps = 0, last_change = 0;
  for (int i = 1; i < 3000; ++i) {
    world.step();
    const WorldChanges& c = world.last_step_changes();
    EXPECT_EQ(c.bodies_or_pulls_added, 0);
    pairs += c.pairs_made - c.pairs_dropped;
    manifolds += c.manifolds_made;
    after_manifold += c.manifolds_made_before;
    peaks += c.contact_peak ? 1 : 0;
    if (c.any()) {
      ++changed_steps;
      last_change = i;
    }
  }
  EXPECT_TRUE(world.touches_ground(0));
  EXPECT_EQ(pairs, 1);  // the body with the ground
  EXPECT_GE(manifolds, 1);
  EXPECT_EQ(after_manifold, manifolds);
  EXPECT_GE(peaks, 1);
  EXPECT_LT(changed_steps, 30);
  EXPECT_LT(last_change, 1000) << "resting, the contact structure stays as it is";
}

}  // namespace
}  // namespace ftasim::engine
