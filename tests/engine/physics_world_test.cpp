// Tests of engine/physics_world: free fall, torque-free rotation and Bullet's mass properties against assembly/.
#include "engine/physics_world.h"

#include <cmath>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"

namespace ftasim::engine {
namespace {

constexpr double kG = 9.80665;

scenario::Scenario scenario_of_level(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  scenario::InitialBody b;
  b.level = level;
  s.initial = {b};
  return s;
}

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

}  // namespace
}  // namespace ftasim::engine
