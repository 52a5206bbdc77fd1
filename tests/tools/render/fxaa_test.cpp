// Tests of tools/render/fxaa: edges get blended, flat regions and kept pixels do not, and threads change nothing.
#include "tools/render/fxaa.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

namespace ftasim::render {
namespace {

constexpr int kW = 64, kH = 48;

// Dark below the line y = 0.6 x + 5 (a shallow slope: the staircase FXAA exists for), light above.
std::vector<std::uint8_t> staircase() {
  std::vector<std::uint8_t> rgb(3 * kW * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::uint8_t v = (y > 0.6 * x + 5) ? 30 : 220;
      for (int c = 0; c < 3; ++c) rgb[3 * (y * kW + x) + c] = v;
    }
  }
  return rgb;
}

TEST(Fxaa, AFlatImageIsUnchanged) {
  std::vector<std::uint8_t> in(3 * kW * kH, 117), out(in.size(), 0);
  fxaa(in, out, kW, kH);
  EXPECT_EQ(out, in);
}

TEST(Fxaa, AStaircaseEdgeIsBlendedAndNothingElse) {
  const auto in = staircase();
  std::vector<std::uint8_t> out(in.size());
  fxaa(in, out, kW, kH);
  int blended = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * kW + x);
      const double distance = std::abs(y - (0.6 * x + 5)) / std::sqrt(1 + 0.36);
      if (distance > 2.5) {
        EXPECT_EQ(out[i], in[i]) << "far from the edge at " << x << ", " << y;
      }
      EXPECT_GE(out[i], 30);
      EXPECT_LE(out[i], 220);
      if (out[i] != 30 && out[i] != 220) ++blended;
      EXPECT_EQ(out[i], out[i + 1]);  // grey stays grey
    }
  }
  EXPECT_GT(blended, kW / 2) << "the edge has intermediate shades along its length";
}

TEST(Fxaa, KeptPixelsAreLeftAlone) {
  const auto in = staircase();
  std::vector<std::uint8_t> keep(kW * kH, 0), out(in.size());
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW / 2; ++x) keep[y * kW + x] = 1;  // the left half
  }
  fxaa(in, out, kW, kH, keep);
  int right_changed = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * kW + x);
      if (x < kW / 2) EXPECT_EQ(out[i], in[i]);
      else right_changed += out[i] != in[i];
    }
  }
  EXPECT_GT(right_changed, 0);
}

TEST(Fxaa, OneThreadOrManyGiveTheSameBytes) {
  std::vector<std::uint8_t> in(3 * 640 * 360);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);  // busy: edges everywhere
  std::vector<std::uint8_t> many(in.size()), one(in.size());
  fxaa(in, many, 640, 360);
  {
    tbb::global_control only(tbb::global_control::max_allowed_parallelism, 1);
    fxaa(in, one, 640, 360);
  }
  EXPECT_NE(many, in);
  EXPECT_EQ(many, one);
}

}  // namespace
}  // namespace ftasim::render
