// The axial-force ramp, linear in each channel from white to red or to blue, and its legend as panels and labels.
#include "tools/render/force_ramp.h"

#include <algorithm>
#include <array>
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
  for (std::size_t i = 0; i < 3; ++i) c[i] = static_cast<std::uint8_t>(std::lround(white[i] + a * (end[i] - white[i])));
  return c;
}

void add_force_legend(Scene& s, double scale_N, int x0, int y0, int size) {
  const int bar_w = 22 * size, swatch = size;
  s.panels.push_back({x0 - size, y0 - 2 * size, bar_w + 2 * size + size, 5 * size + size / 2, style::kOverlayPanel});
  s.labels.push_back({x0, y0 - size / 2, "axial force [N]", style::kOverlayText, size});
  for (int i = 0; i < 20; ++i)
    s.panels.push_back(
        {x0 + i * bar_w / 20, y0 + size / 2, bar_w / 20 + 1, swatch, force_colour((i - 9.5) / 9.5 * scale_N, scale_N)});
  s.labels.push_back({x0, y0 + 2 * size + size / 2, fmt::format("-{:.3g} compression", scale_N), style::kOverlayText, size});
  s.labels.push_back(
      {x0 + bar_w - 6 * size, y0 + 2 * size + size / 2, fmt::format("tension +{:.3g}", scale_N), style::kOverlayText, size});
}

}  // namespace ftasim::render
