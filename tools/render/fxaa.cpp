// FXAA on a read-back RGB8 image, on the CPU (rows in parallel with oneTBB; each pixel reads only the input).
#include "tools/render/fxaa.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace ftasim::render {
namespace {

struct Rgb {
  float r, g, b;
};

}  // namespace

void fxaa(std::span<const std::uint8_t> in, std::span<std::uint8_t> out, int width, int height,
          std::span<const std::uint8_t> keep) {
  std::copy(in.begin(), in.end(), out.begin());  // flat regions (most of a frame) stay as they are
  if (width < 3 || height < 3) return;
  // Luma once per pixel (the edge test reads each five times).
  thread_local std::vector<float> luma_buffer;
  luma_buffer.resize(static_cast<std::size_t>(width) * height);
  float* luma = luma_buffer.data();
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 32), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const std::uint8_t* p = in.data() + 3 * static_cast<std::size_t>(y) * width;
      float* l = luma + static_cast<std::size_t>(y) * width;
      for (int x = 0; x < width; ++x) l[x] = (0.299f * p[3 * x] + 0.587f * p[3 * x + 1] + 0.114f * p[3 * x + 2]) * (1.0f / 255.0f);
    }
  });
  // Bilinear sample at (fx, fy) in pixels, pixel centres at i + 0.5, edges clamped.
  const auto at = [&](int x, int y) -> const std::uint8_t* {
    x = std::clamp(x, 0, width - 1);
    y = std::clamp(y, 0, height - 1);
    return in.data() + 3 * (static_cast<std::size_t>(y) * width + x);
  };
  // Inside this margin every sample's four texels are in the image: no clamping.
  const auto sample = [&](float fx, float fy, bool inside) __attribute__((always_inline)) {
    const float sx = fx - 0.5f, sy = fy - 0.5f;
    // Truncation is floor here: inside the margin sx, sy > 0; at the border, at() clamps anyway.
    const int x0 = sx > 0.0f ? static_cast<int>(sx) : static_cast<int>(std::floor(sx));
    const int y0 = sy > 0.0f ? static_cast<int>(sy) : static_cast<int>(std::floor(sy));
    const float u = sx - x0, v = sy - y0;
    const std::uint8_t *a, *b, *c, *d;
    if (inside) {
      a = in.data() + 3 * (static_cast<std::size_t>(y0) * width + x0);
      b = a + 3;
      c = a + 3 * static_cast<std::size_t>(width);
      d = c + 3;
    } else {
      a = at(x0, y0), b = at(x0 + 1, y0), c = at(x0, y0 + 1), d = at(x0 + 1, y0 + 1);
    }
    const float wa = (1 - u) * (1 - v), wb = u * (1 - v), wc = (1 - u) * v, wd = u * v;
    return Rgb{wa * a[0] + wb * b[0] + wc * c[0] + wd * d[0], wa * a[1] + wb * b[1] + wc * c[1] + wd * d[1],
               wa * a[2] + wb * b[2] + wc * c[2] + wd * d[2]};
  };
  constexpr int kSpan = 8;  // the longest blend reaches kSpan / 2 + 1 pixels away
  // The border rows and columns are left as they are (their neighbourhood is not whole).
  tbb::parallel_for(tbb::blocked_range<int>(1, height - 1, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const float* up = luma + static_cast<std::size_t>(y - 1) * width;
      const float* row = up + width;
      const float* down = row + width;
      for (int x = 1; x < width - 1; ++x) {
        const float l_m = row[x], l_nw = up[x - 1], l_ne = up[x + 1], l_sw = down[x - 1], l_se = down[x + 1];
        const float l_min = std::min({l_m, l_nw, l_ne, l_sw, l_se}), l_max = std::max({l_m, l_nw, l_ne, l_sw, l_se});
        // Not an edge: a contrast below 1/8 of the local maximum, or below 1/16 in dark regions
        // (FXAA 3.11's "console" thresholds; lower ones also smooth the shading of tubes).
        if (l_max - l_min < std::max(0.0625f, 0.125f * l_max)) continue;
        const std::size_t i = static_cast<std::size_t>(y) * width + x;
        if (!keep.empty() && keep[i] != 0) continue;
        // Along the edge: perpendicular to the luma gradient of the diagonal neighbours.
        float dx = -((l_nw + l_ne) - (l_sw + l_se)), dy = (l_nw + l_sw) - (l_ne + l_se);
        const float reduce = std::max((l_nw + l_ne + l_sw + l_se) * (0.25f * 0.125f), 1.0f / 128.0f);
        const float scale = 1.0f / (std::min(std::abs(dx), std::abs(dy)) + reduce);
        dx = std::clamp(dx * scale, -8.0f, 8.0f);
        dy = std::clamp(dy * scale, -8.0f, 8.0f);
        const float cx = x + 0.5f, cy = y + 0.5f;
        const bool inside = x > kSpan && y > kSpan && x < width - 1 - kSpan && y < height - 1 - kSpan;
        const Rgb a1 = sample(cx + dx * (1.0f / 3.0f - 0.5f), cy + dy * (1.0f / 3.0f - 0.5f), inside);
        const Rgb a2 = sample(cx + dx * (2.0f / 3.0f - 0.5f), cy + dy * (2.0f / 3.0f - 0.5f), inside);
        const Rgb b1 = sample(cx - 0.5f * dx, cy - 0.5f * dy, inside), b2 = sample(cx + 0.5f * dx, cy + 0.5f * dy, inside);
        const Rgb a{0.5f * (a1.r + a2.r), 0.5f * (a1.g + a2.g), 0.5f * (a1.b + a2.b)};
        const Rgb b{0.5f * a.r + 0.25f * (b1.r + b2.r), 0.5f * a.g + 0.25f * (b1.g + b2.g), 0.5f * a.b + 0.25f * (b1.b + b2.b)};
        const float l_b = (0.299f * b.r + 0.587f * b.g + 0.114f * b.b) * (1.0f / 255.0f);
        const Rgb& pick = (l_b < l_min || l_b > l_max) ? a : b;
        // Blends of bytes stay within 0..255: round half up.
        out[3 * i] = static_cast<std::uint8_t>(pick.r + 0.5f);
        out[3 * i + 1] = static_cast<std::uint8_t>(pick.g + 0.5f);
        out[3 * i + 2] = static_cast<std::uint8_t>(pick.b + 0.5f);
      }
    }
  });
}

}  // namespace ftasim::render
