// Tests of engine/rotation_vector: axis times angle for angles up to pi, the short way round, scale-free, the identity.
#include "engine/rotation_vector.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(RotationVector, IsTheAxisTimesTheAngle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (const double angle : {1e-9, 1e-3, 0.3, 1.0, 2.5, kPi - 1e-6}) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis));
    EXPECT_LT((rotation_vector(q) - angle * axis).norm(), 1e-15 * (1 + angle)) << angle;
  }
}

// A turn by more than pi is the shorter turn the other way; q and -q are one rotation.
TEST(RotationVector, TakesTheShortWayRound) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.3, -1).normalized();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(1.5 * kPi, axis));  // w < 0
  ASSERT_LT(q.w(), 0);
  EXPECT_LT((rotation_vector(q) - (-0.5 * kPi) * axis).norm(), 1e-14);
  const Eigen::Quaterniond p(Eigen::AngleAxisd(0.7, axis));
  const Eigen::Quaterniond minus_p(-p.coeffs());
  EXPECT_EQ(rotation_vector(p), rotation_vector(minus_p));  // negation is exact
}

// The pull constraint passes Bullet's product of unit quaternions without renormalising it.
TEST(RotationVector, DoesNotDependOnTheQuaternionsScale) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.8, Eigen::Vector3d(0, 1, 1).normalized()));
  for (const double scale : {1.0 + 1e-12, 0.5, 3.0}) {
    const Eigen::Quaterniond scaled(scale * q.coeffs());
    EXPECT_LT((rotation_vector(scaled) - rotation_vector(q)).norm(), 1e-15) << scale;
  }
}

TEST(RotationVector, TheIdentityAndTinyTurnsAreFinite) {
  EXPECT_EQ(rotation_vector(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
  EXPECT_EQ(rotation_vector(Eigen::Quaterniond(-1, 0, 0, 0)), Eigen::Vector3d::Zero());
  // The norm squares its components, so turns below about 1e-154 rad underflow to none at all
  // (not 0 / 0); far above that the small-angle result is exact.
  EXPECT_EQ(rotation_vector(Eigen::Quaterniond(1, 1e-200, 0, 0)), Eigen::Vector3d::Zero());
  const Eigen::Vector3d w = rotation_vector(Eigen::Quaterniond(1, 1e-100, 0, 0));
  EXPECT_DOUBLE_EQ(w.x(), 2e-100);
}

}  // namespace
}  // namespace ftasim::engine
