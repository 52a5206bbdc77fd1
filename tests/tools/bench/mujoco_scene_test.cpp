// Tests of tools/bench/mujoco_scene: MuJoCo's model equals assembly/'s, qfrc_applied frames, and MuJoCo and ftasim fly alike.
#include "tools/bench/mujoco_scene.h"

#include <stdexcept>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "engine/simulation.h"
#include "tools/bench/hover_bench.h"

namespace ftasim::bench {
namespace {

constexpr double kG = 9.80665;

void run(MujocoScene& s) {
  while (!s.finished()) s.step();
}
void run(engine::Simulation& s) {
  while (!s.finished()) s.step();
}

void expect_matrix_near(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double tol, const std::string& what) {
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << what << "\n" << a << "\nvs\n" << b;
}

TEST(MujocoScene, AssemblyMassAndInertiaEqualAssemblys) {
  for (int level = 0; level <= 3; ++level) {
    const scenario::Scenario scene = hover_scenario(level, scenario::Representation::Collapsed, 0.01);
    MujocoScene mj(scene);
    const assembly::AssemblyMass am = assembly::assembly_mass(scene.module, level);
    const MujocoMass got = mj.mass(0);
    const double scale = am.total.inertia_kgm2.cwiseAbs().maxCoeff();
    EXPECT_NEAR(got.mass_kg, am.total.mass_kg, 1e-12 * am.total.mass_kg) << "level " << level;
    EXPECT_LT(got.com_B.norm(), 1e-12) << "the body frame sits at the com, level " << level;
    expect_matrix_near(got.inertia_B_kgm2, am.total.inertia_kgm2, 1e-9 * scale, fmt::format("level {}", level));
    EXPECT_EQ(mj.geom_count(), 1 + static_cast<int>(assembly::modules_in_level(level)));  // ground + one per module
    // Its com starts where the engine puts it: the geometric centre plus the com offset.
    const engine::BodyState s = mj.body_state(0);
    EXPECT_LT((s.com_W - (Eigen::Vector3d(0, 0, kHoverAltitude_m) + am.total.com_m)).norm(), 1e-12);
  }
}

TEST(MujocoScene, FreeModulesCarryTheTargetAssemblysLatches) {
  const scenario::Scenario scene = free_scenario(16, 0.01);
  MujocoScene mj(scene);
  ASSERT_EQ(mj.body_count(), 16);
  assembly::ModuleSpec spec = scene.module;
  spec.latch.mode = assembly::LatchMode::On;  // a level-2 target: every module has latches
  const assembly::AssemblyMass am = assembly::assembly_mass(spec, 0);
  for (int b = 0; b < 16; ++b) {
    const MujocoMass got = mj.mass(b);
    EXPECT_NEAR(got.mass_kg, am.total.mass_kg, 1e-12);
    expect_matrix_near(got.inertia_B_kgm2, am.total.inertia_kgm2, 1e-9 * am.total.inertia_kgm2.norm(), "module");
  }
}

// The wrench path of step(): force along world axes, torque about body axes, both at the com.
TEST(MujocoScene, AppliedWrenchGivesNewtonEulerAccelerations) {
  scenario::Scenario scene = hover_scenario(1, scenario::Representation::Collapsed, 0.01);
  scene.initial[0].rpy_deg = {20.0, -10.0, 35.0};  // so that body and world axes differ
  MujocoScene mj(scene);
  const MujocoMass mass = mj.mass(0);
  const Eigen::Matrix3d R = mj.body_state(0).q_WB.toRotationMatrix();
  const Eigen::Matrix3d I_W = R * mass.inertia_B_kgm2 * R.transpose();
  const Eigen::Vector3d gravity(0, 0, -kG);

  const BodyAcceleration none = mj.acceleration_under(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((none.linear_W - gravity).norm(), 1e-12);
  EXPECT_LT(none.angular_W.norm(), 1e-12);

  const Eigen::Vector3d force(3.0, -2.0, 40.0);
  const BodyAcceleration pushed = mj.acceleration_under(0, force, Eigen::Vector3d::Zero());
  EXPECT_LT((pushed.linear_W - (force / mass.mass_kg + gravity)).norm(), 1e-12);
  EXPECT_LT(pushed.angular_W.norm(), 1e-12) << "a force at the com turns nothing";

  const Eigen::Vector3d torque(0.7, -0.3, 0.2);
  const BodyAcceleration turned = mj.acceleration_under(0, Eigen::Vector3d::Zero(), torque);
  const Eigen::Vector3d expected = I_W.ldlt().solve(torque);
  EXPECT_LT((turned.angular_W - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((turned.linear_W - gravity).norm(), 1e-12);
}

TEST(MujocoScene, SpinningBodyFeelsItsGyroscopicTorque) {
  // At omega != 0 with no torque, Euler's equations give I alpha = -omega x I omega.
  scenario::Scenario scene = hover_scenario(1, scenario::Representation::Collapsed, 0.01);
  scene.initial[0].rpy_deg = {5.0, 15.0, -40.0};
  scene.initial[0].angular_velocity_rad_s = {0.8, -1.5, 2.0};  // body frame
  MujocoScene mj(scene);
  const engine::BodyState s = mj.body_state(0);
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Matrix3d I_W = R * mj.mass(0).inertia_B_kgm2 * R.transpose();
  EXPECT_LT((R.transpose() * s.omega_W - Eigen::Vector3d(0.8, -1.5, 2.0)).norm(), 1e-12);
  const Eigen::Vector3d expected = -I_W.ldlt().solve(s.omega_W.cross(I_W * s.omega_W));
  ASSERT_GT(expected.norm(), 1e-3);  // level 1 is not a sphere: the test has teeth
  const BodyAcceleration a = mj.acceleration_under(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((a.angular_W - expected).norm(), 1e-9 * expected.norm());
}

TEST(MujocoScene, EitherGroundStopsAFallAsACrash) {
  for (const MujocoGround ground : {MujocoGround::Plane, MujocoGround::Box}) {
    scenario::Scenario scene = hover_scenario(0, scenario::Representation::Collapsed, 1.0);
    scene.initial[0].position_m = {0.0, 0.0, 0.6};
    scene.initial[0].velocity_m_s = {0.0, 0.0, -5.0};  // faster than the controller can brake
    MujocoScene mj(scene, ground);
    run(mj);
    EXPECT_EQ(mj.status(), "crashed");
    EXPECT_LT(mj.steps(), 200);
    EXPECT_GT(mj.body_state(0).com_W.z(), 0.0) << "it stopped on the ground, not under it";
  }
}

TEST(MujocoScene, HoverStaysPut) {
  const scenario::Scenario scene = hover_scenario(1, scenario::Representation::Collapsed, 2.0);
  MujocoScene mj(scene);
  run(mj);
  ASSERT_EQ(mj.status(), "ok");
  EXPECT_EQ(mj.steps(), 2000);
  EXPECT_LT(mj.position_error_m(), 1e-4);
  EXPECT_LT(mj.body_state(0).velocity_W.norm(), 1e-4);
}

// The mirrored closed loop computes what the engine's does, independently of the integrators:
// after one step both rotor banks hold speeds computed from the same initial state (the
// constructors' start-up control with the rotors at rest, then the first step's control with
// them spinning, and one motor-lag update), for one disturbed assembly and several free bodies.
TEST(MujocoScene, ControllerCommandsEqualTheEnginesOnTheSameState) {
  // Disturbances small enough that no rotor sits on a bound: every part of the loop (PID,
  // friction feed-forward, allocation nearest the current speeds) shows in every command.
  scenario::Scenario assembly = hover_scenario(2, scenario::Representation::Collapsed, 0.01);
  assembly.initial[0].velocity_m_s = {0.05, -0.03, 0.02};
  assembly.initial[0].rpy_deg = {0.2, -0.1, 0.0};
  scenario::Scenario fleet = free_scenario(4, 0.01);
  fleet.initial[1].rpy_deg = {0.3, 0.0, 0.0};
  fleet.initial[2].velocity_m_s = {0.0, 0.05, -0.04};
  const auto& p3 = fleet.initial[3].position_m;  // a setpoint 2 cm away
  fleet.initial[3].waypoints = {scenario::Waypoint{0.0, {p3[0] + 0.02, p3[1] + 0.01, p3[2]}, 0.0, {}}};
  for (const scenario::Scenario& scene : {assembly, fleet}) {
    MujocoScene mj(scene);
    engine::Simulation sim(scene);
    mj.step();
    sim.step();
    ASSERT_EQ(mj.rotors().size(), sim.rotors().size());
    const auto& r = scene.module.rotor;
    for (std::size_t i = 0; i < sim.rotors().size(); ++i) {
      const double ours = sim.rotor_state().speed_rad_s[i];
      ASSERT_GT(ours, r.speed_min_rad_s) << scene.name << " rotor " << i;
      ASSERT_LT(ours, r.speed_max_rad_s) << scene.name << " rotor " << i;
      EXPECT_NEAR(mj.rotor_state().speed_rad_s[i], ours, 1e-9 * ours) << scene.name << " rotor " << i;
    }
  }
}

TEST(MujocoScene, RefusesWhatItDoesNotMirror) {
  scenario::Scenario open_loop = hover_scenario(0, scenario::Representation::Collapsed, 0.01);
  open_loop.sim.rotor_commands.file = "commands.csv";
  open_loop.sim.rotor_commands.t_s = {0.0};
  open_loop.sim.rotor_commands.rotors = 4;
  open_loop.sim.rotor_commands.speed_rad_s = {1500.0, 1500.0, 1500.0, 1500.0};
  EXPECT_THROW(MujocoScene{open_loop}, std::invalid_argument);
}

// Both simulators under the same controller, rotors and drag end a 2 s flight of the level-1
// assembly within 1 mm: once holding a hover, once recovering from a push and a tilt.
void expect_same_flight(const scenario::Scenario& scene) {
  MujocoScene mj(scene);
  engine::Simulation sim(scene);
  run(mj);
  run(sim);
  ASSERT_EQ(mj.status(), "ok");
  ASSERT_EQ(sim.status(), engine::RunStatus::Ok);
  ASSERT_EQ(mj.steps(), sim.steps());
  const Eigen::Vector3d a = mj.body_position_W(0), b = sim.body_position_W(0);
  EXPECT_LT((a - b).norm(), 1e-3) << "mujoco " << a.transpose() << ", ftasim " << b.transpose();
  const Eigen::Quaterniond qa = mj.body_state(0).q_WB, qb = sim.body_state(0).q_WB;
  EXPECT_LT(qa.angularDistance(qb), 1e-3);
}

TEST(MujocoScene, HoverEndsWithinAMillimetreOfFtasims) {
  expect_same_flight(hover_scenario(1, scenario::Representation::Collapsed, 2.0));
}

TEST(MujocoScene, DisturbedHoverEndsWithinAMillimetreOfFtasims) {
  scenario::Scenario scene = hover_scenario(1, scenario::Representation::Collapsed, 2.0);
  scene.initial[0].velocity_m_s = {0.3, -0.2, 0.1};
  scene.initial[0].rpy_deg = {4.0, -3.0, 10.0};
  scene.initial[0].angular_velocity_rad_s = {0.2, 0.1, -0.3};
  {
    // The disturbance is real: the body has moved by centimetres by the end.
    MujocoScene mj(scene);
    run(mj);
    EXPECT_GT((mj.body_position_W(0) - Eigen::Vector3d(0, 0, kHoverAltitude_m)).norm(), 0.02);
  }
  expect_same_flight(scene);
}

// The LQR flies MuJoCo's body too (the loop is the engine's own per-body steps).
TEST(MujocoScene, DisturbedLqrHoverEndsWithinAMillimetreOfFtasims) {
  scenario::Scenario scene = hover_scenario(1, scenario::Representation::Collapsed, 2.0);
  scene.controller.type = scenario::ControllerType::Lqr;
  scene.initial[0].velocity_m_s = {0.3, -0.2, 0.1};
  scene.initial[0].rpy_deg = {4.0, -3.0, 10.0};
  expect_same_flight(scene);
}

}  // namespace
}  // namespace ftasim::bench
