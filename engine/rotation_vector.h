// rotation_vector: axis times angle of a quaternion's rotation, the short way round; the one copy the docking wrench and the pull constraint share.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ftasim::engine {

// The rotation of q as its axis times its angle, the angle in [0, pi] (q and -q give the same
// vector). q is taken as given, not renormalised: the angle atan2(|v|, w) and the axis v / |v|
// do not change when q is scaled, so a q a few ulps off unit norm gives the same vector to
// rounding. The pull constraint passes Bullet's product of two unit quaternions as it is and the
// docking wrench normalises its own first, each as it did with its own copy of this function:
// the arithmetic is the same operation for operation, so outputs stayed byte for byte.
inline Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond s = q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q;  // the short way round
  const double n = s.vec().norm();
  // Below this the axis is lost in rounding (and 2 atan2(n, w) / n would divide 0 by 0).
  if (n < 1e-300) return Eigen::Vector3d::Zero();
  return (2.0 * std::atan2(n, s.w()) / n) * s.vec();
}

}  // namespace ftasim::engine
