// Tests of tools/render/replay_values and the rotor colours: every value a replay can hold is drawn or left out, never indexed with.
#include "tools/render/replay_values.h"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/tools/render/test_replay.h"
#include "tools/render/style.h"

namespace ftasim::render {
namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr float kInff = std::numeric_limits<float>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A frame view of one module with this pose (x y z qw qx qy qz); the other spans stay empty.
struct OneModule {
  std::array<float, 7> pose;
  engine::ReplayFrameView view() const {
    engine::ReplayFrameView v;
    v.module_pose = std::span<const float>(pose.data(), pose.size());
    return v;
  }
};

TEST(ReplayValues, ThrustColourTakesAnyNumberAndNaNIsTheUnknownGrey) {
  EXPECT_EQ(style::thrust_colour(kNaN), style::kUnknownRotor);
  EXPECT_EQ(style::thrust_colour(-kNaN), style::kUnknownRotor);
  EXPECT_EQ(style::thrust_colour(kInf), style::thrust_colour(1.0));
  EXPECT_EQ(style::thrust_colour(1e300), style::thrust_colour(1.0));
  EXPECT_EQ(style::thrust_colour(-kInf), style::thrust_colour(0.0));
  EXPECT_EQ(style::thrust_colour(-1e300), style::thrust_colour(0.0));
  // The grey is on no point of the ramp, nor the failure's red: it cannot be mistaken for a thrust.
  for (int i = 0; i <= 1000; ++i) EXPECT_NE(style::thrust_colour(i / 1000.0), style::kUnknownRotor) << i;
  EXPECT_NE(style::kUnknownRotor, style::kFailedRotor);
}

TEST(ReplayValues, RotorSpeedsThatAreNotFiniteOrHaveNoMaximumAreUnknown) {
  const double max = 2930.0;
  for (const double speed : {kNaN, kInf, -kInf}) {
    EXPECT_FALSE(style::rotor_speed_known(speed, max)) << speed;
    EXPECT_EQ(style::rotor_colour(speed, max), style::kUnknownRotor) << speed;
  }
  for (const double bad_max : {0.0, -1.0, kNaN, kInf}) {
    EXPECT_FALSE(style::rotor_speed_known(1000.0, bad_max)) << bad_max;
    EXPECT_EQ(style::rotor_colour(1000.0, bad_max), style::kUnknownRotor) << bad_max;
  }
  // Huge finite speeds are full thrust (the square overflows to infinity, which is clamped).
  EXPECT_EQ(style::rotor_colour(1e38, max), style::thrust_colour(1.0));
  EXPECT_EQ(style::rotor_colour(-1e38, max), style::thrust_colour(1.0));
  EXPECT_EQ(style::rotor_colour(1e38, 1e-300), style::thrust_colour(1.0));
  EXPECT_EQ(style::rotor_colour(0.5 * max, max), style::thrust_colour(0.25));
}

TEST(ReplayValues, OnlyFiniteNearbyPosesWithANonZeroQuaternionAreDrawn) {
  struct Case {
    std::array<float, 7> pose;
    bool drawn;
  };
  const std::vector<Case> cases = {
      {{0, 0, 1, 1, 0, 0, 0}, true},
      {{-9.9e4f, 9.9e4f, -9.9e4f, 1, 0, 0, 0}, true},   // within kDrawableRange_m
      {{1e5f, 0, 1, 0.5f, 0.5f, 0.5f, 0.5f}, true},     // on it
      {{kNaNf, 0, 1, 1, 0, 0, 0}, false},
      {{0, kNaNf, 1, 1, 0, 0, 0}, false},
      {{0, 0, kInff, 1, 0, 0, 0}, false},
      {{-kInff, 0, 1, 1, 0, 0, 0}, false},
      {{1e38f, 0, 1, 1, 0, 0, 0}, false},               // finite, but past the drawable range
      {{0, -1.01e5f, 1, 1, 0, 0, 0}, false},
      {{0, 0, 1, 0, 0, 0, 0}, false},                   // the zero quaternion is no attitude
      {{0, 0, 1, kNaNf, 0, 0, 0}, false},
      {{0, 0, 1, 1, 0, kInff, 0}, false},
      {{0, 0, 1, 1e38f, 1e38f, 0, 0}, true},            // any finite non-zero length is normalised
      {{0, 0, 1, 0, 1e-30f, 0, 0}, true},
      {{0, 0, 1, 0, 0, 1e-45f, 0}, true},               // a subnormal
      {{0, 0, 1, 2, 0, 0, 0}, true},
  };
  for (const Case& c : cases) {
    const OneModule m{c.pose};
    EXPECT_EQ(module_drawn(m.view(), 0), c.drawn) << ::testing::PrintToString(c.pose);
    if (!c.drawn) continue;
    // A drawn module's rotation is a rotation: finite and orthonormal.
    const Eigen::Matrix3f R = module_rotation(m.view(), 0);
    EXPECT_TRUE(R.allFinite()) << ::testing::PrintToString(c.pose);
    EXPECT_LT((R * R.transpose() - Eigen::Matrix3f::Identity()).norm(), 1e-5f) << ::testing::PrintToString(c.pose);
    EXPECT_TRUE(module_position(m.view(), 0).allFinite());
  }
}

TEST(ReplayValues, HugeAndTinyQuaternionsTurnAsTheirUnitQuaternion) {
  const OneModule unit{{0, 0, 1, 0.6f, 0.8f, 0, 0}};
  const Eigen::Matrix3f expected = module_rotation(unit.view(), 0);
  EXPECT_GT((expected - Eigen::Matrix3f::Identity()).norm(), 0.5f);  // a real turn, not the identity
  for (const float scale : {1e38f / 0.8f, 1e20f, 1e-30f, 1e-38f}) {
    const OneModule q{{0, 0, 1, 0.6f * scale, 0.8f * scale, 0, 0}};
    EXPECT_LT((module_rotation(q.view(), 0) - expected).norm(), 1e-5f) << scale;
  }
}

TEST(ReplayValues, HeadersWhoseSizesCannotBeFramedAreNamed) {
  EXPECT_EQ(header_problem(testing::test_header(1)), std::nullopt);
  const auto problem = [](auto change) {
    engine::ReplayHeader h = testing::test_header(1);
    change(h);
    return header_problem(h).value_or("");
  };
  EXPECT_NE(problem([](auto& h) { h.module_edge_m = 0.0; }).find("module_edge_m 0 cannot be drawn"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.module_edge_m = -1.0; }).find("module_edge_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.module_edge_m = 1e300; }).find("module_edge_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.module_edge_m = kNaN; }).find("module_edge_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.submodule_edge_m = 2.0 * h.module_edge_m; }).find("submodule_edge_m"),
            std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.submodule_edge_m = 0.0; }).find("submodule_edge_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.rotor_radius_m = -0.1; }).find("rotor_radius_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.rotor_radius_m = 1e30; }).find("rotor_radius_m"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.rotor_hub_m[2][1] = 1e9; }).find("rotor_hub_m of rotor 3"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.rotor_axis[3][0] = 1e300; }).find("rotor_axis of rotor 4"), std::string::npos);
  EXPECT_NE(problem([](auto& h) { h.rotor_axis[0][2] = kInf; }).find("rotor_axis of rotor 1"), std::string::npos);
  // A maximum speed of zero is drawable: every rotor is then the unknown grey.
  EXPECT_EQ(problem([](auto& h) { h.rotor_speed_max_rad_s = 0.0; }), "");
  for (const auto& message : {problem([](auto& h) { h.module_edge_m = 0.0; }),
                              problem([](auto& h) { h.rotor_axis[3][0] = 1e300; })}) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(ReplayValues, ObstaclesAndPathPointsAreDrawnWithinTheDrawableRange) {
  EXPECT_TRUE(point_drawn({1e5, -1e5, 0.0}));
  EXPECT_FALSE(point_drawn({1.01e5, 0.0, 0.0}));
  EXPECT_FALSE(point_drawn({0.0, kNaN, 0.0}));
  EXPECT_FALSE(point_drawn({0.0, 0.0, -kInf}));
  engine::ReplayObstacle box;
  box.size_m = {2.0, 1.0, 3.0};
  EXPECT_TRUE(obstacle_drawn(box));
  box.yaw_deg = 1e300;  // finite: drawn, turned by what it comes to modulo a turn
  EXPECT_TRUE(obstacle_drawn(box));
  box.size_m[1] = 1e300;
  EXPECT_FALSE(obstacle_drawn(box));
  engine::ReplayObstacle pillar;
  pillar.shape = engine::ReplayObstacleShape::Cylinder;
  pillar.size_m = {1e300, 1e300, 1e300};  // a box's field: not a cylinder's
  EXPECT_TRUE(obstacle_drawn(pillar));
  pillar.height_m = 2e5;
  EXPECT_FALSE(obstacle_drawn(pillar));
  pillar.height_m = 2.0;
  pillar.centre_m[0] = -2e5;
  EXPECT_FALSE(obstacle_drawn(pillar));
}

TEST(ReplayValues, AnObstaclesWorldBoxHoldsItTurned) {
  engine::ReplayObstacle box;
  box.size_m = {2.0, 1.0, 3.0};
  box.yaw_deg = 90.0;
  EXPECT_TRUE(obstacle_half_extent(box).isApprox(Eigen::Vector3f(0.5f, 1.0f, 1.5f), 1e-6f));
  box.yaw_deg = 45.0 + 360.0;
  const float d = static_cast<float>(1.5 / std::sqrt(2.0));  // (1 + 0.5) / sqrt 2 on each horizontal axis
  EXPECT_TRUE(obstacle_half_extent(box).isApprox(Eigen::Vector3f(d, d, 1.5f), 1e-6f));
  engine::ReplayObstacle pillar;
  pillar.shape = engine::ReplayObstacleShape::Cylinder;
  pillar.radius_m = 0.3;
  pillar.height_m = 4.0;
  EXPECT_EQ(obstacle_half_extent(pillar), Eigen::Vector3f(0.3f, 0.3f, 2.0f));
}

}  // namespace
}  // namespace ftasim::render
