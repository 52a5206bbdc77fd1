// Tests of engine/rotor_bank: motor lag against its exponential, rotor wrench terms against hand computations, the state carried over a new rotor order.
#include "engine/rotor_bank.h"

#include <cmath>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

assembly::Rotor rotor_at(const Eigen::Vector3d& p, int spin, double eta = 1.0) {
  return assembly::Rotor{assembly::RotorId{0}, p, Eigen::Vector3d::UnitZ(), spin, eta};
}

TEST(RotorBank, MotorLagFollowsTheExponential) {
  assembly::RotorSpec spec;
  spec.speed_min_rad_s = 0.0;
  RotorBank bank;
  const std::vector<assembly::Rotor> one{rotor_at({0, 0, 0}, 1)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  RotorState s = bank.initial_state();
  s.set_command(0, 2000.0);
  const double dt = 1e-3;
  for (int i = 1; i <= 90; ++i) {
    bank.update_motors(s, dt);
    // w(t) = c (1 - exp(-t / tau)) from rest, exactly at every step (the lag is integrated exactly).
    EXPECT_NEAR(s.speed_rad_s[0], 2000.0 * (1.0 - std::exp(-i * dt / 0.03)), 1e-9);
  }
}

TEST(RotorBank, CommandsAreClampedAndFailedRotorsStop) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;  // ideal motor: follows at once
  RotorBank bank;
  const std::vector<assembly::Rotor> two{rotor_at({0, 0, 0}, 1), rotor_at({1, 0, 0}, -1)};
  bank.add_body(two, Eigen::Vector3d::Zero(), spec);
  RotorState s = bank.initial_state();
  s.set_command(0, 5000.0);
  s.set_command(1, 10.0);
  bank.update_motors(s, 1e-3);
  EXPECT_DOUBLE_EQ(s.speed_rad_s[0], spec.speed_max_rad_s);
  EXPECT_DOUBLE_EQ(s.speed_rad_s[1], spec.speed_min_rad_s);
  bank.set_failed(s, 0, true);
  bank.update_motors(s, 1e-3);
  EXPECT_DOUBLE_EQ(s.speed_rad_s[0], 0.0);
}

TEST(RotorBank, WrenchOfASteadyRotor) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;
  spec.speed_min_rad_s = 0.0;
  RotorBank bank;
  // A CCW rotor at (0.2, 0.1, 0) with efficiency 0.5, body com at the origin.
  const std::vector<assembly::Rotor> one{rotor_at({0.2, 0.1, 0.0}, +1, 0.5)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  RotorState s = bank.initial_state();
  s.set_command(0, 1500.0);
  bank.update_motors(s, 1e-3);  // reaches 1500 at once
  bank.update_motors(s, 1e-3);  // and stays: no spin-up torque now
  const double w = 1500.0, T = 0.5 * spec.k_thrust_N_per_rad2s2 * w * w;
  const Wrench wr = bank.body_wrench(s, 0, 1, Eigen::Vector3d::Zero());
  EXPECT_NEAR(wr.force_B.z(), T, 1e-12);
  EXPECT_NEAR(wr.force_B.head<2>().norm(), 0.0, 1e-15);
  // r x (0, 0, T) = (0.1 T, -0.2 T, 0); a CCW rotor's reaction turns the body clockwise (-z).
  EXPECT_NEAR(wr.torque_B.x(), 0.1 * T, 1e-12);
  EXPECT_NEAR(wr.torque_B.y(), -0.2 * T, 1e-12);
  EXPECT_NEAR(wr.torque_B.z(), -(spec.k_drag_Nm_per_rad2s2 * w * w + spec.k_friction_Nm_s_per_rad * w), 1e-12);
}

TEST(RotorBank, GyroscopicAndSpinUpTorques) {
  assembly::RotorSpec spec;
  spec.speed_min_rad_s = 0.0;
  spec.k_drag_Nm_per_rad2s2 = 0.0;
  spec.k_friction_Nm_s_per_rad = 0.0;
  RotorBank bank;
  const std::vector<assembly::Rotor> one{rotor_at({0, 0, 0}, -1)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  RotorState s = bank.initial_state();
  s.set_command(0, 1000.0);
  bank.update_motors(s, 1e-3);
  const double w = s.speed_rad_s[0], dw = w / 1e-3;  // from rest in one step
  const Eigen::Vector3d omega(0.5, 0.0, 0.0);
  const Wrench wr = bank.body_wrench(s, 0, 1, omega);
  // h = s I_r w e_z with s = -1; gyroscopic -omega x h; spin-up -s I_r dw/dt e_z.
  const Eigen::Vector3d h(0, 0, -spec.inertia_kgm2 * w);
  const Eigen::Vector3d expected = -omega.cross(h) + Eigen::Vector3d(0, 0, spec.inertia_kgm2 * dw);
  EXPECT_LT((wr.torque_B - expected).norm(), 1e-12);
}

// Each rotor's own thrust and couple, placed at its hub, add up to the body's wrench.
TEST(RotorBank, EachRotorsLoadSumsToTheBodysWrench) {
  assembly::RotorSpec spec;
  RotorBank bank;
  std::vector<assembly::Rotor> rotors;
  for (int k = 0; k < 5; ++k)
    rotors.push_back(assembly::Rotor{assembly::RotorId{k}, Eigen::Vector3d(0.3 * k, -0.2 + 0.1 * k, 0.05 * k),
                                     Eigen::Vector3d(0.1 * k, 0.0, 1.0).normalized(), k % 2 ? 1 : -1, 1.0 - 0.05 * k});
  const Eigen::Vector3d com(0.2, -0.1, 0.03);
  bank.add_body(rotors, com, spec);
  RotorState s = bank.initial_state();
  for (std::size_t i = 0; i < 5; ++i) s.set_command(i, 300.0 + 80.0 * static_cast<double>(i));
  bank.apply_fault(s, 3, kFaultDegraded, 0.0, 0.6);
  bank.update_motors(s, 1e-3);
  const Eigen::Vector3d omega(0.4, -0.3, 0.9);
  const Wrench whole = bank.body_wrench(s, 0, 5, omega);
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 5; ++i) {
    Eigen::Vector3d f, c;
    bank.rotor_load(s, i, omega, f, c);
    EXPECT_LT(f.cross(rotors[i].axis).norm(), 1e-12 * f.norm()) << "thrust along the axis";
    force += f;
    torque += (rotors[i].pos_m - com).cross(f) + c;
  }
  EXPECT_LT((force - whole.force_B).norm(), 1e-12 * whole.force_B.norm());
  EXPECT_LT((torque - whole.torque_B).norm(), 1e-12 * whole.force_B.norm());
}

TEST(RotorBank, ShaftEnergyOfASteadyRotor) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;
  spec.speed_min_rad_s = 0.0;
  RotorBank bank;
  const std::vector<assembly::Rotor> one{rotor_at({0, 0, 0}, 1)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  RotorState s = bank.initial_state();
  s.set_command(0, 2000.0);
  for (int i = 0; i < 1000; ++i) bank.update_motors(s, 1e-3);
  const double w = 2000.0;
  // 1 s at shaft power (k_D w^2 + k_F w) w.
  EXPECT_NEAR(s.shaft_energy_J, (spec.k_drag_Nm_per_rad2s2 * w * w + spec.k_friction_Nm_s_per_rad * w) * w, 1e-9);
}

// A merge rebuilds the bank with the bodies in a new order: each rotor's state follows its flat
// id, rotors new to the bank start at rest, and a failure keeps its bounds.
TEST(RotorBank, TakeStateFollowsTheFlatIds) {
  assembly::RotorSpec spec;
  const auto rotor = [](int id) { return assembly::Rotor{assembly::RotorId{id}, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1, 1.0}; };
  RotorBank old_bank;
  old_bank.add_body(std::vector{rotor(0), rotor(1)}, Eigen::Vector3d::Zero(), spec);
  old_bank.add_body(std::vector{rotor(2)}, Eigen::Vector3d::Zero(), spec);
  RotorState old_state = old_bank.initial_state();
  for (std::size_t i = 0; i < 3; ++i) old_state.set_speed(i, 1000.0 + 100.0 * static_cast<double>(i));
  old_bank.set_failed(old_state, 1, true);
  old_state.shaft_energy_J = 7.5;
  RotorBank bank;  // rotor 2's body first, then a body new to the bank (rotor 3), then rotors 0 and 1
  bank.add_body(std::vector{rotor(2)}, Eigen::Vector3d::Zero(), spec);
  bank.add_body(std::vector{rotor(3)}, Eigen::Vector3d::Zero(), spec);
  bank.add_body(std::vector{rotor(0), rotor(1)}, Eigen::Vector3d::Zero(), spec);
  const RotorState s = bank.take_state(old_bank, old_state);
  ASSERT_TRUE(s.fits(4));
  EXPECT_EQ(s.speed_rad_s, (std::vector<double>{1200.0, 0.0, 1000.0, 1100.0}));
  EXPECT_EQ(s.fault, (std::vector<std::uint8_t>{kNoFault, kNoFault, kNoFault, kFaultOff}));
  EXPECT_EQ(s.upper_rad_s[3], 0.0);
  EXPECT_EQ(s.upper_rad_s[2], spec.speed_max_rad_s);
  EXPECT_EQ(s.shaft_energy_J, 7.5);
  EXPECT_NE(s.bounds_version, old_state.bounds_version);  // the bodies' cached bounds are rebuilt
}

}  // namespace
}  // namespace ftasim::engine
