// Which of a replay's values the renderer draws: the one test for a module's pose, for a path's point and an obstacle, a safe normalisation, and the header's drawable sizes.
#include "tools/render/replay_values.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>

namespace ftasim::render {

bool module_drawn(const engine::ReplayFrameView& f, int m) {
  const float* q = &f.module_pose[7 * static_cast<std::size_t>(m)];
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(q[i]) <= kDrawableRange_m)) return false;  // NaN fails every comparison
  }
  bool any_nonzero = false;
  for (int i = 3; i < 7; ++i) {
    if (!std::isfinite(q[i])) return false;
    any_nonzero = any_nonzero || q[i] != 0.0f;
  }
  return any_nonzero;
}

Eigen::Matrix3f module_rotation(const engine::ReplayFrameView& f, int m) {
  const float* q = &f.module_pose[7 * static_cast<std::size_t>(m)];
  Eigen::Quaternionf quat(q[3], q[4], q[5], q[6]);
  const float length2 = quat.squaredNorm();
  // The common case exactly as before (same bytes); otherwise the largest component scaled to 1 first.
  if (!(length2 >= std::numeric_limits<float>::min() && length2 <= std::numeric_limits<float>::max())) {
    const float largest = quat.coeffs().cwiseAbs().maxCoeff();
    if (largest > 0.0f && std::isfinite(largest)) quat.coeffs() /= largest;
  }
  return quat.normalized().toRotationMatrix();
}

bool point_drawn(const std::array<double, 3>& p_m) {
  for (const double x : p_m) {
    if (!(std::abs(x) <= static_cast<double>(kDrawableRange_m))) return false;
  }
  return true;
}

bool obstacle_drawn(const engine::ReplayObstacle& o) {
  if (!point_drawn(o.centre_m)) return false;
  if (o.shape == engine::ReplayObstacleShape::Box) return point_drawn(o.size_m) && std::isfinite(o.yaw_deg);
  return point_drawn({o.radius_m, o.height_m, 0.0});
}

Eigen::Vector3f obstacle_half_extent(const engine::ReplayObstacle& o) {
  if (o.shape == engine::ReplayObstacleShape::Cylinder)
    return Eigen::Vector3f(static_cast<float>(o.radius_m), static_cast<float>(o.radius_m), static_cast<float>(0.5 * o.height_m));
  const double yaw_rad = std::fmod(o.yaw_deg, 360.0) * std::numbers::pi / 180.0;
  const double c = std::abs(std::cos(yaw_rad)), s = std::abs(std::sin(yaw_rad));
  const double hx = 0.5 * o.size_m[0], hy = 0.5 * o.size_m[1];
  return Eigen::Vector3f(static_cast<float>(c * hx + s * hy), static_cast<float>(s * hx + c * hy), static_cast<float>(0.5 * o.size_m[2]));
}

std::optional<std::string> header_problem(const engine::ReplayHeader& h) {
  constexpr double kMaxSize_m = 100.0, kMaxAxis = 1000.0;
  const auto within = [](double x, double lo, double hi) { return x >= lo && x <= hi; };  // false for NaN
  if (!(h.module_edge_m > 0.0) || !within(h.module_edge_m, 0.0, kMaxSize_m))
    return fmt::format("module_edge_m {} cannot be drawn (expected more than 0 and at most 100 m)", h.module_edge_m);
  if (!(h.submodule_edge_m > 0.0) || !within(h.submodule_edge_m, 0.0, h.module_edge_m))
    return fmt::format("submodule_edge_m {} cannot be drawn (expected more than 0 and at most module_edge_m {})",
                       h.submodule_edge_m, h.module_edge_m);
  if (!within(h.rotor_radius_m, 0.0, kMaxSize_m))
    return fmt::format("rotor_radius_m {} cannot be drawn (expected 0 to 100 m)", h.rotor_radius_m);
  for (int k = 0; k < 4; ++k) {
    for (int a = 0; a < 3; ++a) {
      const auto ku = static_cast<std::size_t>(k), au = static_cast<std::size_t>(a);
      if (!within(h.rotor_hub_m[ku][au], -kMaxSize_m, kMaxSize_m))
        return fmt::format("rotor_hub_m of rotor {} cannot be drawn (expected coordinates within 100 m)", k + 1);
      if (!within(h.rotor_axis[ku][au], -kMaxAxis, kMaxAxis))
        return fmt::format("rotor_axis of rotor {} cannot be drawn (expected components within 1000)", k + 1);
    }
  }
  return std::nullopt;
}

}  // namespace ftasim::render
