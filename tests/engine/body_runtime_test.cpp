// Tests of engine/body_runtime's guidance: steps and linear paths, the reference velocity the
// controllers feed back, and a slow linear approach flown closed loop against the same move as a step.
#include "engine/body_runtime.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/lqr_controller.h"
#include "engine/pid_controller.h"
#include "engine/simulation.h"

namespace ftasim::engine {
namespace {

using scenario::Guidance;
using scenario::Path;
using scenario::Waypoint;

constexpr double kDeg = std::numbers::pi / 180.0;

// A body starting at (0, 0, 1), level, heading 0: to (0.5, 0, 1) heading 90 deg at 2 s, then
// to (0.5, 1, 2) heading 450 deg (a full turn more, as written) at 4 s.
scenario::InitialBody two_segments(Path path) {
  scenario::InitialBody b;
  b.position_m = {0.0, 0.0, 1.0};
  b.path = path;
  b.waypoints = {Waypoint{2.0, {0.5, 0.0, 1.0}, 90.0, {0.0, 0.0, 90.0}},
                 Waypoint{4.0, {0.5, 1.0, 2.0}, 450.0, {0.0, 0.0, 90.0}}};
  return b;
}

// A body's design (only its script matters to guidance) and its flight state.
struct Guided {
  BodyDesign design;
  BodyFlight flight;
};
Guided runtime(const scenario::InitialBody& spec) {
  Guided b;
  b.design.spec = &spec;
  return b;
}
bool guide_body(Guided& b, double t_s) { return engine::guide_body(b.design, b.flight, t_s); }

TEST(GuideBody, LinearPathInterpolatesFromTheStartAndHoldsTheLast) {
  const scenario::InitialBody spec = two_segments(Path::Linear);
  Guided b = runtime(spec);
  // The first segment starts from the start position at t = 0: 0.5 m in 2 s.
  EXPECT_FALSE(guide_body(b, 0.0));
  EXPECT_EQ(b.flight.waypoint, BodyFlight::kNoWaypoint);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.25, 0.0, 0.0));
  EXPECT_EQ(b.flight.setpoint.yaw_rad, 0.0);
  EXPECT_FALSE(guide_body(b, 1.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.25, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.25, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 45.0 * kDeg);
  EXPECT_FALSE(guide_body(b, 1.5));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.375, 0.0, 1.0));
  EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 67.5 * kDeg);
  // Waypoint 0 takes over as the reference arrives at it; the second segment: (0, 1, 1) m in 2 s.
  EXPECT_TRUE(guide_body(b, 2.0));
  EXPECT_EQ(b.flight.waypoint, 0u);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.0, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 90.0 * kDeg);
  EXPECT_FALSE(guide_body(b, 3.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 0.5, 1.5));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.0, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 270.0 * kDeg);  // 90 -> 450 as written, not the short way
  // After the last waypoint: it holds, at rest.
  EXPECT_TRUE(guide_body(b, 4.0));
  EXPECT_EQ(b.flight.waypoint, 1u);
  for (const double t : {4.0, 4.5, 100.0}) {
    if (t > 4.0) {
      EXPECT_FALSE(guide_body(b, t));
    }
    EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 1.0, 2.0)) << t;
    EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero()) << t;
    EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 450.0 * kDeg) << t;
  }
}

TEST(GuideBody, SmoothPathFollowsTheMinimumJerkProfile) {
  const scenario::InitialBody spec = two_segments(Path::Smooth);
  Guided b = runtime(spec);
  // Segment 1, (0.5, 0, 0) m in 2 s, starts at rest ...
  guide_body(b, 0.0);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
  // ... is half-way at mid-time (s(1/2) = 1/2) at 1.875 times the mean speed (s'(1/2) = 15/8) ...
  guide_body(b, 1.0);
  EXPECT_NEAR((b.flight.setpoint.position_W - Eigen::Vector3d(0.25, 0.0, 1.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((b.flight.setpoint.velocity_W - Eigen::Vector3d(1.875 * 0.25, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(b.flight.setpoint.yaw_rad, 45.0 * kDeg, 1e-15);
  // ... at u = 1/4: s = 10/64 - 15/256 + 6/1024 = 0.103515625 of the way, s' = 30/16 * 9/16.
  guide_body(b, 0.5);
  EXPECT_NEAR(b.flight.setpoint.position_W.x(), 0.5 * 0.103515625, 1e-15);
  EXPECT_NEAR(b.flight.setpoint.velocity_W.x(), 0.25 * 30.0 / 16.0 * 9.0 / 16.0, 1e-15);
  // ... and each segment starts and ends at rest.
  EXPECT_TRUE(guide_body(b, 2.0));
  EXPECT_NEAR(b.flight.setpoint.velocity_W.norm(), 0.0, 1e-15);
  guide_body(b, 3.0);
  EXPECT_NEAR((b.flight.setpoint.position_W - Eigen::Vector3d(0.5, 0.5, 1.5)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((b.flight.setpoint.velocity_W - 1.875 * Eigen::Vector3d(0.0, 0.5, 0.5)).norm(), 0.0, 1e-15);
  guide_body(b, 4.0);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 1.0, 2.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
}

TEST(GuideBody, SplinePathFliesItsCurveThroughTheWaypointsAndHoldsTheLast) {
  const scenario::InitialBody spec = two_segments(Path::Spline);
  Guided b = runtime(spec);
  b.design.spline.emplace(flight_spline_of(spec));
  const assembly::FlightSpline& curve = *b.design.spline;
  ASSERT_EQ(curve.knots(), 3u);  // the start pose at 0, then both waypoints
  EXPECT_EQ(curve.values()[0], Eigen::Vector4d(0.0, 0.0, 1.0, 0.0));
  EXPECT_EQ(curve.values()[2], Eigen::Vector4d(0.5, 1.0, 2.0, 450.0));
  for (const double t : {0.0, 0.7, 1.3, 2.6, 3.9}) {
    EXPECT_EQ(guide_body(b, t), false) << t;
    const auto x = curve.at(t);
    EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(x.value.head<3>())) << t;
    EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(x.rate.head<3>())) << t;
    EXPECT_EQ(b.flight.setpoint.acceleration_W, Eigen::Vector3d(x.accel.head<3>())) << t;
    EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, x.value[3] * kDeg) << t;
    if (t == 1.3) break;  // the waypoint at 2 s takes over next
  }
  // Waypoint 0 takes over as the reference passes it, still moving (the spline does not stop).
  EXPECT_TRUE(guide_body(b, 2.0));
  EXPECT_EQ(b.flight.waypoint, 0u);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 0.0, 1.0));
  EXPECT_GT(b.flight.setpoint.velocity_W.norm(), 0.2);
  EXPECT_FALSE(guide_body(b, 3.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(curve.at(3.0).value.head<3>()));
  // After the last waypoint: it holds, at rest.
  EXPECT_TRUE(guide_body(b, 4.0));
  EXPECT_EQ(b.flight.waypoint, 1u);
  for (const double t : {4.5, 100.0}) {
    EXPECT_FALSE(guide_body(b, t));
    EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 1.0, 2.0)) << t;
    EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero()) << t;
    EXPECT_EQ(b.flight.setpoint.acceleration_W, Eigen::Vector3d::Zero()) << t;
    EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 450.0 * kDeg) << t;
  }
}

TEST(GuideBody, LinearPathAdvancesOverSkippedWaypoints) {
  // A guidance call may come after several waypoints' times: it lands on the right segment.
  const scenario::InitialBody spec = two_segments(Path::Linear);
  Guided b = runtime(spec);
  EXPECT_TRUE(guide_body(b, 3.5));
  EXPECT_EQ(b.flight.waypoint, 0u);
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 0.75, 1.75));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.0, 0.5, 0.5));
}

TEST(GuideBody, StepsHoldEachWaypointWithZeroVelocityAndRebuildOnlyOnAChange) {
  const scenario::InitialBody spec = two_segments(Path::Steps);
  Guided b = runtime(spec);
  EXPECT_FALSE(guide_body(b, 0.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
  // Between changes the setpoint is left alone (a marker written into it survives).
  b.flight.setpoint.position_W.x() = 7.0;
  EXPECT_FALSE(guide_body(b, 1.9));
  EXPECT_EQ(b.flight.setpoint.position_W.x(), 7.0);
  EXPECT_TRUE(guide_body(b, 2.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 0.0, 1.0));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 90.0 * kDeg);
  b.flight.setpoint.position_W.x() = 7.0;
  EXPECT_FALSE(guide_body(b, 3.0));
  EXPECT_EQ(b.flight.setpoint.position_W.x(), 7.0);
  EXPECT_TRUE(guide_body(b, 4.0));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.5, 1.0, 2.0));
}

TEST(GuideBody, LinearPositionGuidanceLeavesTheAttitudeAlone) {
  // Position guidance does not use attitude_WB: along a segment only position and yaw move.
  const scenario::InitialBody spec = two_segments(Path::Linear);
  Guided b = runtime(spec);
  guide_body(b, 0.0);
  b.flight.setpoint.attitude_WB(0, 1) = 7.0;
  guide_body(b, 1.0);
  EXPECT_EQ(b.flight.setpoint.attitude_WB(0, 1), 7.0);
}

TEST(GuideBody, LinearAttitudeGuidanceInterpolatesTheAnglesAndTheAltitude) {
  scenario::InitialBody spec;
  spec.position_m = {0.0, 0.0, 1.0};
  spec.rpy_deg = {0.0, 0.0, 30.0};  // the start: level at yaw 30
  spec.guidance = Guidance::Attitude;
  spec.path = Path::Linear;
  spec.waypoints = {Waypoint{2.0, {0.0, 0.0, 2.0}, 0.0, {10.0, -20.0, 50.0}},
                    Waypoint{4.0, {0.0, 0.0, 2.0}, 0.0, {10.0, -20.0, 50.0}},
                    Waypoint{6.0, {0.0, 0.0, 2.0}, 0.0, {0.0, 0.0, 50.0}}};
  Guided b = runtime(spec);
  guide_body(b, 0.0);
  EXPECT_EQ(b.flight.setpoint.attitude_WB, rotation_from_rpy_deg({0.0, 0.0, 30.0}));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d(0.0, 0.0, 0.5));
  guide_body(b, 1.0);
  EXPECT_EQ(b.flight.setpoint.attitude_WB, rotation_from_rpy_deg({5.0, -10.0, 40.0}));
  EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(0.0, 0.0, 1.5));
  // A segment that keeps the attitude does not recompute it.
  EXPECT_TRUE(guide_body(b, 2.0));
  EXPECT_EQ(b.flight.setpoint.attitude_WB, rotation_from_rpy_deg({10.0, -20.0, 50.0}));
  EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
  b.flight.setpoint.attitude_WB(0, 1) = 7.0;
  guide_body(b, 3.0);
  EXPECT_EQ(b.flight.setpoint.attitude_WB(0, 1), 7.0);
  EXPECT_TRUE(guide_body(b, 4.0));
  guide_body(b, 5.5);
  EXPECT_EQ(b.flight.setpoint.attitude_WB, rotation_from_rpy_deg({2.5, -5.0, 50.0}));
}

TEST(GuideBody, WithoutWaypointsALinearPathHoldsTheStart) {
  scenario::InitialBody spec;
  spec.position_m = {1.0, 2.0, 3.0};
  spec.rpy_deg = {0.0, 0.0, 45.0};
  spec.path = Path::Linear;
  Guided b = runtime(spec);
  for (const double t : {0.0, 1.0, 10.0}) {
    EXPECT_FALSE(guide_body(b, t));
    EXPECT_EQ(b.flight.setpoint.position_W, Eigen::Vector3d(1.0, 2.0, 3.0));
    EXPECT_EQ(b.flight.setpoint.velocity_W, Eigen::Vector3d::Zero());
    EXPECT_DOUBLE_EQ(b.flight.setpoint.yaw_rad, 45.0 * kDeg);
  }
}

// ---- the controllers feed back the velocity error ----

ControlState moving_at(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  ControlState s;
  s.position_W = position;
  s.velocity_W = velocity;
  s.R_WB = Eigen::Matrix3d::Identity();
  s.omega_B = Eigen::Vector3d::Zero();
  return s;
}

TEST(ReferenceVelocity, PidOnTheMovingReferenceCommandsWhatItDoesAtRestOnAHeldOne) {
  const Eigen::Matrix3d inertia = Eigen::Vector3d(0.01, 0.011, 0.02).asDiagonal();
  const Eigen::Vector3d v(0.1, -0.05, 0.02), p(0.3, 0.2, 1.0);
  Setpoint moving, held;
  moving.position_W = held.position_W = p;
  moving.velocity_W = v;
  const CascadedPid pid(scenario::PidSpec{}, 0.74, inertia, 0.002);
  PidState a, b, c;
  EXPECT_EQ(pid.update(a, moving_at(p, v), moving), pid.update(b, moving_at(p, Eigen::Vector3d::Zero()), held));
  // Moving off a held reference is damped: the commanded thrust leans back against the motion.
  const Eigen::Vector4d damped = pid.update(c, moving_at(p, Eigen::Vector3d(0.0, 0.0, 0.1)), held);
  EXPECT_LT(damped[0], 0.74 * 9.80665);
}

TEST(ReferenceVelocity, LqrErrorStateHoldsTheVelocityError) {
  const Eigen::Matrix3d inertia = Eigen::Vector3d(0.01, 0.011, 0.02).asDiagonal();
  const LqrController lqr(scenario::LqrSpec{}, 0.74, inertia, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.2, 0.05));
  const Eigen::Vector3d v(0.1, -0.05, 0.02), p(0.3, 0.2, 1.0);
  Setpoint sp;
  sp.position_W = p;
  sp.yaw_rad = 0.5;
  ControlState s = moving_at(p, v);
  s.R_WB = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const assembly::StateVector at_rest = lqr.error_state(s, sp);
  EXPECT_TRUE(at_rest.segment<3>(assembly::kVelU).isApprox(s.R_WB.transpose() * v, 1e-15));
  sp.velocity_W = v;
  const assembly::StateVector tracking = lqr.error_state(s, sp);
  EXPECT_EQ(tracking.segment<3>(assembly::kVelU), Eigen::Vector3d::Zero());
  EXPECT_EQ(tracking.head<6>(), at_rest.head<6>());
  EXPECT_EQ(tracking.tail<3>(), at_rest.tail<3>());
}

// ---- closed loop: a 0.5 m approach over 5 s, linear against steps ----

struct Approach {
  double max_speed_m_s = 0.0;
  double max_ramp_error_m = 0.0;   // from the linear reference, while it moves
  double max_settled_error_m = 0.0;  // the same from 1.5 s into the ramp to its end
  double max_late_lag_m = 0.0;     // the same over the ramp's last 2 s
  double final_error_m = 0.0;
  double overshoot_m = 0.0;        // the farthest past the last waypoint (x beyond 0.5 m)
};

// One Tetracopter at (0, 0, 3) holds until 1 s, then goes 0.5 m along x to arrive at 6 s
// (0.1 m/s with path: linear), and holds there until 10 s.
Approach fly_approach(Path path) {
  scenario::Scenario s;
  scenario::InitialBody b;
  b.position_m = {0.0, 0.0, 3.0};
  b.path = path;
  b.waypoints = {Waypoint{1.0, {0.0, 0.0, 3.0}, 0.0, {}}, Waypoint{6.0, {0.5, 0.0, 3.0}, 0.0, {}}};
  s.initial = {b};
  s.sim.duration_s = 10.0;
  Simulation sim(s);
  Approach a;
  while (!sim.finished()) {
    sim.step();
    const double t = sim.time_s();
    const Eigen::Vector3d p = sim.body_position_W(0);
    a.max_speed_m_s = std::max(a.max_speed_m_s, sim.body_state(0).velocity_W.norm());
    if (t >= 1.0 && t <= 6.0) {
      const double error = (p - Eigen::Vector3d(0.1 * (t - 1.0), 0.0, 3.0)).norm();
      a.max_ramp_error_m = std::max(a.max_ramp_error_m, error);
      if (t >= 2.5) a.max_settled_error_m = std::max(a.max_settled_error_m, error);
      if (t >= 4.0) a.max_late_lag_m = std::max(a.max_late_lag_m, error);
    }
    a.final_error_m = (p - Eigen::Vector3d(0.5, 0.0, 3.0)).norm();
    a.overshoot_m = std::max(a.overshoot_m, p.x() - 0.5);
  }
  EXPECT_EQ(sim.status(), engine::RunStatus::Ok);
  return a;
}

TEST(GuideBody, LinearApproachStaysSlowWhereTheSameStepRushes) {
  // The docking limit on the closing speed is 0.15 m/s. Measured with the default PID: linear
  // peaks at 0.121 m/s, its error from the ramp 3.1 cm in the first half second (the reference's
  // velocity step is an acceleration impulse), 1.6 cm from 1.5 s on, 0.3 cm at the end of the
  // ramp (no kd v / kp = 14 cm lag: the velocity error is fed back); the step peaks at 0.31 m/s.
  const Approach linear = fly_approach(Path::Linear), steps = fly_approach(Path::Steps);
  EXPECT_LT(linear.max_speed_m_s, 0.15);
  EXPECT_LT(linear.max_ramp_error_m, 0.035);
  EXPECT_LT(linear.max_settled_error_m, 0.02);
  EXPECT_LT(linear.max_late_lag_m, 0.005);
  EXPECT_LT(linear.final_error_m, 0.005);
  EXPECT_GT(steps.max_speed_m_s, 0.25);
  EXPECT_GT(steps.max_speed_m_s, 2.0 * linear.max_speed_m_s);
}

TEST(GuideBody, SmoothApproachArrivesWithoutTheLinearOvershoot) {
  // The same 0.5 m in 5 s: the linear path's velocity step at the last waypoint carries the body
  // about 3 cm past it; the minimum-jerk path stops at rest and arrives within millimetres.
  const Approach smooth = fly_approach(Path::Smooth), linear = fly_approach(Path::Linear);
  EXPECT_GT(linear.overshoot_m, 0.02);
  EXPECT_LT(smooth.overshoot_m, 0.005);
  EXPECT_LT(smooth.final_error_m, 0.005);
  EXPECT_LT(smooth.max_speed_m_s, 0.2);  // 1.875 x 0.1 m/s at mid-way, tracked
}

// ---- closed loop: a tour through five waypoints, spline against linear ----

// The largest distance of a Tetracopter from its reference point over the tour's moving part
// (from 0.5 s to the last waypoint), flying the waypoints with `path`; `reference` gives the
// reference position at t.
template <class Reference>
double tour_tracking_error_m(Path path, Reference reference) {
  scenario::Scenario s;
  scenario::InitialBody b;
  b.position_m = {0.0, 0.0, 3.0};
  b.path = path;
  b.waypoints = {Waypoint{2.0, {1.0, 0.0, 3.0}, 0.0, {}}, Waypoint{3.5, {2.0, 1.0, 3.0}, 30.0, {}},
                 Waypoint{5.0, {2.0, 2.0, 3.5}, 60.0, {}}, Waypoint{7.0, {1.0, 3.0, 3.5}, 90.0, {}},
                 Waypoint{9.0, {0.0, 2.0, 3.0}, 90.0, {}}};
  s.initial = {b};
  s.sim.duration_s = 9.0;
  Simulation sim(s);
  double worst = 0.0;
  while (!sim.finished()) {
    sim.step();
    const double t = sim.time_s();
    if (t >= 0.5) worst = std::max(worst, (sim.body_position_W(0) - reference(s.initial[0], t)).norm());
  }
  EXPECT_EQ(sim.status(), engine::RunStatus::Ok);
  return worst;
}

TEST(GuideBody, SplineTourIsTrackedCloserThanTheSameTourFlownLinear) {
  // The spline's velocity and acceleration are continuous and fed forward: the body follows the
  // curve within a few centimetres at about 1 m/s (measured: 1 to 3 cm along the way, 5.2 cm at
  // worst in the last second's braking to the stop). The linear path turns its velocity at once
  // at each waypoint, and the body cuts the corners by more.
  const double spline = tour_tracking_error_m(Path::Spline, [](const scenario::InitialBody& spec, double t) {
    return Eigen::Vector3d(flight_spline_of(spec).at(t).value.head<3>());
  });
  const double linear = tour_tracking_error_m(Path::Linear, [](const scenario::InitialBody& spec, double t) {
    Guided g = runtime(spec);
    engine::guide_body(g.design, g.flight, t);
    return g.flight.setpoint.position_W;
  });
  EXPECT_LT(spline, 0.06);
  EXPECT_GT(linear, 2.0 * spline);
}

}  // namespace
}  // namespace ftasim::engine
