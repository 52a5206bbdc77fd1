// Tests of engine/rotor_bank: motor lag against its exponential, rotor wrench terms against hand computations.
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
  bank.set_command(0, 2000.0);
  const double dt = 1e-3;
  for (int i = 1; i <= 90; ++i) {
    bank.update_motors(dt);
    // w(t) = c (1 - exp(-t / tau)) from rest, exactly at every step (the lag is integrated exactly).
    EXPECT_NEAR(bank.speed_rad_s()[0], 2000.0 * (1.0 - std::exp(-i * dt / 0.03)), 1e-9);
  }
}

TEST(RotorBank, CommandsAreClampedAndFailedRotorsStop) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;  // ideal motor: follows at once
  RotorBank bank;
  const std::vector<assembly::Rotor> two{rotor_at({0, 0, 0}, 1), rotor_at({1, 0, 0}, -1)};
  bank.add_body(two, Eigen::Vector3d::Zero(), spec);
  bank.set_command(0, 5000.0);
  bank.set_command(1, 10.0);
  bank.update_motors(1e-3);
  EXPECT_DOUBLE_EQ(bank.speed_rad_s()[0], spec.speed_max_rad_s);
  EXPECT_DOUBLE_EQ(bank.speed_rad_s()[1], spec.speed_min_rad_s);
  bank.set_failed(0, true);
  bank.update_motors(1e-3);
  EXPECT_DOUBLE_EQ(bank.speed_rad_s()[0], 0.0);
}

TEST(RotorBank, WrenchOfASteadyRotor) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;
  spec.speed_min_rad_s = 0.0;
  RotorBank bank;
  // A CCW rotor at (0.2, 0.1, 0) with efficiency 0.5, body com at the origin.
  const std::vector<assembly::Rotor> one{rotor_at({0.2, 0.1, 0.0}, +1, 0.5)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  bank.set_command(0, 1500.0);
  bank.update_motors(1e-3);  // reaches 1500 at once
  bank.update_motors(1e-3);  // and stays: no spin-up torque now
  const double w = 1500.0, T = 0.5 * spec.k_thrust_N_per_rad2s2 * w * w;
  const Wrench wr = bank.body_wrench(0, 1, Eigen::Vector3d::Zero());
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
  bank.set_command(0, 1000.0);
  bank.update_motors(1e-3);
  const double w = bank.speed_rad_s()[0], dw = w / 1e-3;  // from rest in one step
  const Eigen::Vector3d omega(0.5, 0.0, 0.0);
  const Wrench wr = bank.body_wrench(0, 1, omega);
  // h = s I_r w e_z with s = -1; gyroscopic -omega x h; spin-up -s I_r dw/dt e_z.
  const Eigen::Vector3d h(0, 0, -spec.inertia_kgm2 * w);
  const Eigen::Vector3d expected = -omega.cross(h) + Eigen::Vector3d(0, 0, spec.inertia_kgm2 * dw);
  EXPECT_LT((wr.torque_B - expected).norm(), 1e-12);
}

TEST(RotorBank, ShaftEnergyOfASteadyRotor) {
  assembly::RotorSpec spec;
  spec.motor_time_constant_s = 0.0;
  spec.speed_min_rad_s = 0.0;
  RotorBank bank;
  const std::vector<assembly::Rotor> one{rotor_at({0, 0, 0}, 1)};
  bank.add_body(one, Eigen::Vector3d::Zero(), spec);
  bank.set_command(0, 2000.0);
  for (int i = 0; i < 1000; ++i) bank.update_motors(1e-3);
  const double w = 2000.0;
  // 1 s at shaft power (k_D w^2 + k_F w) w.
  EXPECT_NEAR(bank.shaft_energy_J(), (spec.k_drag_Nm_per_rad2s2 * w * w + spec.k_friction_Nm_s_per_rad * w) * w, 1e-9);
}

}  // namespace
}  // namespace ftasim::engine
