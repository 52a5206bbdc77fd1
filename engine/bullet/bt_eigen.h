// bt() and eig(): exact conversions between Bullet's and Eigen's vectors and quaternions, for the adapter's sources only.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

static_assert(sizeof(btScalar) == 8, "ftasim needs Bullet's double-precision build (pkg-config bullet-float64)");

namespace ftasim::engine {

// Component copies (btScalar is double, asserted above), so a value crosses the boundary
// unchanged. Eigen's quaternion constructor takes w first, Bullet's takes it last.
inline btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
inline btQuaternion bt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline Eigen::Quaterniond eig(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }

}  // namespace ftasim::engine
