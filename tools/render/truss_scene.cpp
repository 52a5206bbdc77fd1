// The truss picture: members as tubes on the diverging force ramp, joints as balls, camera framing the whole, title and legend.
#include "tools/render/truss_scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "tools/render/style.h"

namespace ftasim::render {

Rgba force_colour(double force_N, double scale_N) {
  const double t = scale_N > 0.0 && std::isfinite(force_N) ? std::clamp(force_N / scale_N, -1.0, 1.0) : 0.0;
  // White to red (tension) or to blue (compression), linear in each channel.
  const std::array<double, 3> red{178, 24, 43}, blue{33, 102, 172}, white{247, 247, 247};
  const std::array<double, 3>& end = t >= 0.0 ? red : blue;
  const double a = std::abs(t);
  Rgba c{0, 0, 0, 255};
  for (int i = 0; i < 3; ++i)
    c[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::lround(white[static_cast<std::size_t>(i)] + a * (end[static_cast<std::size_t>(i)] - white[static_cast<std::size_t>(i)])));
  return c;
}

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
  // The legend: the ramp in twenty swatches between its end values.
  const int bar_w = 22 * size, swatch = size;
  const int x0 = width_px - bar_w - 4 * size, y0 = height_px - 5 * size;
  s.panels.push_back({x0 - size, y0 - 2 * size, bar_w + 2 * size + size, 5 * size + size / 2, style::kOverlayPanel});
  s.labels.push_back({x0, y0 - size / 2, "axial force [N]", style::kOverlayText, size});
  for (int i = 0; i < 20; ++i)
    s.panels.push_back({x0 + i * bar_w / 20, y0 + size / 2, bar_w / 20 + 1, swatch, force_colour((i - 9.5) / 9.5 * scale, scale)});
  s.labels.push_back({x0, y0 + 2 * size + size / 2, fmt::format("-{:.3g} compression", scale), style::kOverlayText, size});
  s.labels.push_back({x0 + bar_w - 6 * size, y0 + 2 * size + size / 2, fmt::format("tension +{:.3g}", scale), style::kOverlayText, size});
  return s;
}

}  // namespace ftasim::render
