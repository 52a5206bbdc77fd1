// The truss picture: members as tubes on the diverging force ramp, joints as balls, camera framing the whole, title and legend.
#include "tools/render/truss_scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "tools/render/style.h"

namespace ftasim::render {

Scene truss_scene(const std::vector<Eigen::Vector3d>& nodes_m, const std::vector<std::array<int, 2>>& bars,
                  const std::vector<double>& axial_force_N, const std::string& title, int width_px, int height_px) {
  Scene s;
  if (nodes_m.empty()) return s;
  Eigen::Vector3d lo = nodes_m.front(), hi = nodes_m.front();
  for (const auto& p : nodes_m) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d lift(0.0, 0.0, -lo.z());  // its lowest joint on the ground
  const Eigen::Vector3f centre = ((lo + hi) / 2.0 + lift).cast<float>();
  const float radius = static_cast<float>(std::max(1e-3, (hi - lo).norm() / 2.0));
  s.ground_half_extent_m = 4.0f * radius;
  // A raised three-quarter view, far enough that the bounding sphere fits the vertical field.
  const float fov = s.camera.vertical_fov_deg * 3.14159265f / 180.0f;
  const float distance = 0.85f * radius / std::sin(fov / 2.0f);
  s.camera.target = centre;
  s.camera.eye = centre + distance * Eigen::Vector3f(0.62f, -0.72f, 0.32f).normalized();
  s.camera.near_m = std::max(1e-3f, distance - 2.0f * radius);
  s.camera.far_m = distance + 8.0f * radius;
  double scale = 0.0;
  for (const double f : axial_force_N) scale = std::max(scale, std::isfinite(f) ? std::abs(f) : 0.0);
  // Tubes a few pixels wide whatever the size: the real 5 mm tube is under a pixel on a 2-assembly.
  const float tube_m = std::max(0.0025f, radius * 0.006f);
  for (std::size_t m = 0; m < bars.size(); ++m) {
    const auto [a, b] = bars[m];
    s.tubes.push_back({(nodes_m[static_cast<std::size_t>(a)] + lift).cast<float>(), (nodes_m[static_cast<std::size_t>(b)] + lift).cast<float>(),
                       tube_m, force_colour(m < axial_force_N.size() ? axial_force_N[m] : 0.0, scale)});
  }
  for (const auto& p : nodes_m) s.spheres.push_back({(p + lift).cast<float>(), 1.6f * tube_m, {120, 120, 120, 255}});
  const int size = std::max(11, height_px / 50);
  const int pad = size / 2;
  s.labels.push_back({2 * pad, 2 * pad + size, title, style::kOverlayText, size, style::kOverlayPanel, pad});
  // The legend: the ramp in twenty swatches between its end values, in the bottom right.
  add_force_legend(s, scale, width_px - 26 * size, height_px - 5 * size, size);
  return s;
}

}  // namespace ftasim::render
