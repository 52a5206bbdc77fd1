// The camera's view and projection matrices, and the CPU projection of a world point that the pixel tests compare with.
#include "tools/render/scene.h"

#include <cmath>
#include <numbers>

namespace ftasim::render {

Eigen::Matrix4f view_matrix(const Camera& camera) {
  // Right-handed look-at: the camera looks down its -z.
  const Eigen::Vector3f f = (camera.target - camera.eye).normalized();
  Eigen::Vector3f up = camera.up.normalized();
  if (std::abs(f.dot(up)) > 0.999f) up = Eigen::Vector3f::UnitY();  // looking straight down: y up on screen
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(camera.eye);
  m(1, 3) = -u.dot(camera.eye);
  m(2, 3) = f.dot(camera.eye);
  return m;
}

Eigen::Matrix4f projection_matrix(const Camera& camera, int width_px, int height_px) {
  const float aspect = static_cast<float>(width_px) / static_cast<float>(height_px);
  const float t = 1.0f / std::tan(0.5f * camera.vertical_fov_deg * std::numbers::pi_v<float> / 180.0f);
  const float n = camera.near_m, f = camera.far_m;
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2.0f * f * n / (n - f);
  p(3, 2) = -1.0f;
  return p;
}

Projected project(const Camera& camera, int width_px, int height_px, const Eigen::Vector3f& p_W) {
  const Eigen::Vector4f clip = projection_matrix(camera, width_px, height_px) * view_matrix(camera) * p_W.homogeneous();
  Projected out;
  out.in_front = clip.w() > 0.0f;
  const float x_ndc = clip.x() / clip.w(), y_ndc = clip.y() / clip.w();
  // GL's window transform: pixel centres at half-integers; image rows counted from the top.
  out.pixel = {0.5f * (x_ndc + 1.0f) * static_cast<float>(width_px),
               0.5f * (1.0f - y_ndc) * static_cast<float>(height_px)};
  return out;
}

}  // namespace ftasim::render
