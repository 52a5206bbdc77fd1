// Closed-loop roll-step responses of n-assemblies, n = 0..3: how the attitude time constant grows with the level (PHYSICS.md 4).
//
// PHYSICS.md section 4 reports the paper's claim that an n-assembly behaves like the module with
// its characteristic time multiplied by 2^n. docs/control.md derives, open loop, what that needs;
// these tests measure it closed loop in the engine (Bullet, motor lag, allocation, 500 Hz
// control): a small roll step in attitude guidance, collapsed representation, and the time
// constant tau = the time after the step at which the roll first reaches 63.2 % of the step
// (linear interpolation between physics steps). Three controllers:
//
//  (a) the default cascaded PID. Its rate loop multiplies the commanded angular acceleration by
//      the body's own inertia, so the loop it closes is phi'' = alpha whatever the level: the
//      same response at every level as long as no rotor saturates. tau_n / tau_0 = 1.
//  (b) the same PID with its attitude-loop gains scaled as a time scaling t -> 2^n t: each gain
//      in 1/s (attitude_kp, yaw_kp, rate_kp) divided by 2^n, the one in 1/s^2 (rate_ki) by 4^n.
//      The loop's characteristic polynomial s^3 + kr s^2 + (kr ka + ki) s + ki ka then has its
//      every root divided by 2^n, so its response is the module's slowed by exactly 2^n; the PI
//      zero ki / kr moves with the poles (scaling ki by 2^-n would leave it behind). Only what is
//      not scaled, the 30 ms motor lag and the 2 ms control period, moves tau_n / tau_0 off 2^n.
//  (c) the LQR with its default weights. Its torque weight is relative to each axis' torque
//      authority, so what sets its speed is the angular acceleration authority A_n / I_n, which
//      halves per level (docs/control.md: authority ~ 8^n, inertia ~ 16^n).
//
// Each measurement is also checked against the single-axis linear model of its loop (below),
// which is what explains the numbers: the motor lag makes the module's loop a little less damped
// and so a few per cent faster to 63 % than the lag-free design, which puts (b) slightly above
// 2^n; and the LQR's roll gain, designed with the lateral position and velocity states (tilt is
// how it moves sideways), falls by less than the authority, so (c) grows by less than sqrt 2.
#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Small signal at every level: the default PID's peak torque demand is I_n rate_kp attitude_kp
// step, against an authority that grows 2x slower than I_n; at level 3 a 2 degree step already
// clips the allocation for 8 ms, 1.5 degrees does not (nor does it for any other case).
constexpr double kStepDeg = 1.5;
constexpr double kStepAt_s = 0.5;
constexpr double kFraction = 1.0 - 1.0 / std::numbers::e;  // 0.632
constexpr int kLevels = 4;                                 // n = 0..3

enum class Case { DefaultPid, ScaledPid, Lqr };

scenario::Scenario roll_step(int level, Case c) {
  scenario::Scenario s;
  s.assembly.level = level;
  s.assembly.representation = scenario::Representation::Collapsed;
  scenario::InitialBody b;
  b.level = level;
  b.position_m = {0.0, 0.0, 10.0};
  b.guidance = scenario::Guidance::Attitude;
  b.waypoints = {scenario::Waypoint{0.0, b.position_m, 0.0, {0.0, 0.0, 0.0}},
                 scenario::Waypoint{kStepAt_s, b.position_m, 0.0, {kStepDeg, 0.0, 0.0}}};
  s.initial = {b};
  s.sim.duration_s = 30.0;  // an upper bound: measure() stops as soon as it has what it needs
  if (c == Case::Lqr) s.controller.type = scenario::ControllerType::Lqr;
  if (c == Case::ScaledPid) {
    const double slow = std::ldexp(1.0, level);  // 2^n
    scenario::PidSpec& g = s.controller.pid;
    g.attitude_kp_per_s /= slow;
    g.yaw_kp_per_s /= slow;
    g.rate_kp_per_s /= slow;
    g.rate_ki_per_s2 /= slow * slow;
  }
  return s;
}

// The single-axis linear model of a roll loop: phi'' = a, the angular acceleration a following the
// command alpha through the rotors' first-order lag tau_m (thrust ~ w^2 lags with w's time
// constant, to first order), continuous control (the 2 ms control period left out), and
// alpha = kr e + ki int e with e = ka (phi_ref - phi) - p. The cascaded PID is that loop; the
// LQR's roll row alpha = k_phi (phi_ref - phi) - k_p p is too, with kr = k_p, ka = k_phi / k_p,
// ki = 0. Returns the 63.2 % time of a unit step.
double linear_tau_s(double ka, double kr, double ki, double tau_m) {
  constexpr double dt = 1e-5;
  double phi = 0, p = 0, a = 0, integral = 0, t = 0, phi_prev = 0;
  while (t < 30.0) {
    const double e = ka * (1.0 - phi) - p;
    integral += e * dt;
    const double alpha = kr * e + ki * integral;
    a = tau_m > 0 ? a + (alpha - a) * dt / tau_m : alpha;
    p += a * dt;
    phi += p * dt;
    t += dt;
    if (phi >= kFraction) return t - dt * (phi - kFraction) / (phi - phi_prev);
    phi_prev = phi;
  }
  return NAN;
}

struct StepResponse {
  double tau_s = NAN;        // time after the step to 63.2 % of it; NaN if never reached
  double linear_tau_s = NAN;  // the same from linear_tau_s() with this body's gains
  double peak = 0.0;         // largest roll over the step, as a fraction of the step
  double final = 0.0;        // roll at the end of the run, fraction of the step
  double cross_axis = 0.0;   // largest |pitch| or |yaw| after the step, fraction of the roll step
  bool saturated = false;    // any allocation clipped, at any control update
  std::string status;
};

// Runs the step until 8 time constants after the 63.2 % crossing (at least 1 s), or 20 s if the
// response never crosses.
StepResponse measure(int level, Case c) {
  const scenario::Scenario s = roll_step(level, c);
  Simulation sim(s);
  StepResponse r;
  const double tau_m = s.module.rotor.motor_time_constant_s;
  if (const auto& lqr = sim.body(0).lqr) {
    // Angular acceleration per unit state error: the torque rows of K through the inertia.
    const Eigen::Matrix3d I = sim.body(0).model.mass_G.inertia_kgm2;
    const Eigen::MatrixXd k = I.inverse() * lqr->design().K.middleRows<3>(1);
    const double k_phi = k(0, assembly::kRoll), k_p = k(0, assembly::kRateP);
    r.linear_tau_s = linear_tau_s(k_phi / k_p, k_p, 0.0, tau_m);
  } else {
    const scenario::PidSpec& g = s.controller.pid;
    r.linear_tau_s = linear_tau_s(g.attitude_kp_per_s, g.rate_kp_per_s, g.rate_ki_per_s2, tau_m);
  }
  const double step = kStepDeg * kDeg;
  double t_prev = 0.0, roll_prev = 0.0;
  while (!sim.finished()) {
    sim.step();
    r.saturated = r.saturated || sim.flight(0).saturated;
    const Eigen::Matrix3d R = sim.body_state(0).q_WB.toRotationMatrix();
    const double roll = std::atan2(R(2, 1), R(2, 2));  // Z-Y-X Euler angles
    const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const double t = sim.time_s() - kStepAt_s;
    if (t > 0.0) {
      r.peak = std::max(r.peak, roll / step);
      r.cross_axis = std::max({r.cross_axis, std::abs(pitch) / step, std::abs(yaw) / step});
      if (std::isnan(r.tau_s) && roll >= kFraction * step)
        r.tau_s = t_prev + (kFraction * step - roll_prev) / (roll - roll_prev) * (t - t_prev);
      r.final = roll / step;
      if (std::isnan(r.tau_s) ? t > 20.0 : t > std::max(1.0, 8.0 * r.tau_s)) break;
    }
    t_prev = t;
    roll_prev = roll;
  }
  r.status = std::string(status_name(sim.status()));
  return r;
}

struct Row {
  StepResponse level[kLevels];
};

// Runs n = 0..3, prints the row and records it as test properties (so that it can be quoted),
// and checks what every case must do: fly, stay unsaturated, reach 63 % without a wild
// overshoot, settle on the step, leave pitch and yaw alone, and match its linear model.
Row run_levels(Case c, const char* name) {
  Row row;
  std::printf("%-11s %5s %8s %7s %9s %6s %6s %6s\n", name, "level", "tau_ms", "ratio", "linear_ms", "peak", "final",
              "cross");
  for (int n = 0; n < kLevels; ++n) {
    const StepResponse& r = row.level[n] = measure(n, c);
    const double ratio = r.tau_s / row.level[0].tau_s;
    std::printf("%-11s %5d %8.1f %7.3f %9.1f %6.3f %6.3f %6.3f%s\n", name, n, 1e3 * r.tau_s, ratio,
                1e3 * r.linear_tau_s, r.peak, r.final, r.cross_axis, r.saturated ? "  SATURATED" : "");
    const std::string at = "_n" + std::to_string(n);
    ::testing::Test::RecordProperty("tau_ms" + at, std::to_string(1e3 * r.tau_s));
    ::testing::Test::RecordProperty("ratio" + at, std::to_string(ratio));
    ::testing::Test::RecordProperty("linear_tau_ms" + at, std::to_string(1e3 * r.linear_tau_s));
    EXPECT_EQ(r.status, "ok") << "level " << n;
    EXPECT_FALSE(r.saturated) << "level " << n << ": the step is meant to be small signal";
    EXPECT_FALSE(std::isnan(r.tau_s)) << "level " << n << ": the roll never reached 63 % of the step";
    EXPECT_LT(r.peak, 1.15) << "level " << n;                // every design here is near critically damped
    EXPECT_NEAR(r.final, 1.0, 0.05) << "level " << n;        // 8 tau after the crossing
    EXPECT_LT(r.cross_axis, 0.05) << "level " << n;          // a roll step stays a roll step
    // The linear model leaves out the control period, gyroscopic and drag terms and the allocation:
    // they move tau by 1 to 3 %.
    EXPECT_NEAR(r.tau_s / r.linear_tau_s, 1.0, 0.05) << "level " << n;
  }
  std::cout << std::flush;
  return row;
}

TEST(AttitudeStepResponse, DefaultPidKeepsTheTimeConstantAtEveryLevel) {
  // Gains per unit inertia: the same closed loop at every level. What differs (torque margin,
  // allocation over more rotors, gyroscopic and drag terms) moves tau by a few per cent; 15 %
  // leaves room for that and still fails a 2^n or a sqrt 2^n growth at level 1.
  const Row row = run_levels(Case::DefaultPid, "pid");
  for (int n = 1; n < kLevels; ++n) EXPECT_NEAR(row.level[n].tau_s / row.level[0].tau_s, 1.0, 0.15) << "level " << n;
}

TEST(AttitudeStepResponse, PidWithGainsScaledByTwoToTheMinusNSlowsByTwoToTheN) {
  // The paper's claim made to hold: tau_n / tau_0 = 2^n within 15 % (half of the way to the next
  // plausible law, 2^n / sqrt 2 or 2^n sqrt 2, is 15 to 20 %). The unscaled motor lag puts the
  // ratio a few per cent above 2^n: it speeds the module's loop up more than the slower ones'.
  const Row row = run_levels(Case::ScaledPid, "pid 2^-n");
  for (int n = 1; n < kLevels; ++n) {
    const double expected = std::ldexp(1.0, n);
    EXPECT_NEAR(row.level[n].tau_s / row.level[0].tau_s / expected, 1.0, 0.15) << "level " << n;
  }
}

TEST(AttitudeStepResponse, LqrSlowsByLessThanRootTwoPerLevel) {
  // The angular acceleration authority A_n / I_n halves per level. For a double integrator whose
  // torque weight is a fixed fraction of the authority, the LQR's bandwidth falls as the square
  // root of it, so tau grows by at most sqrt 2 per level, and by less while the authority is
  // plentiful (the rate weight then sets a slow pole near rate_deg_s / tilt_deg = 4 /s whatever
  // the authority). With the default weights the lateral position and velocity states stiffen
  // the roll gain further: measured 1.20, 1.23, 1.25 per level, which the linear model with the
  // design's own gains predicts within 2 %. Bounds: strictly growing (at least 1.1), below sqrt 2.
  const Row row = run_levels(Case::Lqr, "lqr");
  for (int n = 1; n < kLevels; ++n) {
    const double per_level = row.level[n].tau_s / row.level[n - 1].tau_s;
    EXPECT_GT(per_level, 1.1) << "level " << n;
    EXPECT_LT(per_level, std::numbers::sqrt2) << "level " << n;
  }
}

}  // namespace
}  // namespace ftasim::engine
