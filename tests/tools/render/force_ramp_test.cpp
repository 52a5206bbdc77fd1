// Tests of tools/render/force_ramp: the diverging blue-white-red ramp and its key in newtons.
#include "tools/render/force_ramp.h"

#include <cmath>

#include <gtest/gtest.h>

namespace ftasim::render {
namespace {

TEST(ForceRamp, TheRampRunsBlueWhiteRed) {
  EXPECT_EQ(force_colour(0.0, 10.0), (Rgba{247, 247, 247, 255}));
  EXPECT_EQ(force_colour(10.0, 10.0), (Rgba{178, 24, 43, 255}));
  EXPECT_EQ(force_colour(-25.0, 10.0), (Rgba{33, 102, 172, 255}));  // beyond the scale: its end
  EXPECT_EQ(force_colour(NAN, 10.0), force_colour(0.0, 10.0));
  EXPECT_EQ(force_colour(5.0, 0.0), force_colour(0.0, 10.0));  // no scale: white
  const Rgba half = force_colour(5.0, 10.0);
  EXPECT_GT(half[0], half[2]);  // reddish
  EXPECT_LT(half[0], 247);
}

TEST(ForceRamp, TheKeyIsTwentySwatchesFromBlueToRedWithItsEndsInNewtons) {
  Scene s;
  add_force_legend(s, 12.5, 100, 200, 12);
  ASSERT_EQ(s.panels.size(), 21u);  // the panel, then the swatches left to right
  EXPECT_EQ(s.panels[1].colour, force_colour(-12.5, 12.5));
  EXPECT_EQ(s.panels[20].colour, force_colour(12.5, 12.5));
  for (std::size_t i = 1; i < s.panels.size(); ++i) {
    EXPECT_GE(s.panels[i].x_px, s.panels[0].x_px);
    EXPECT_LE(s.panels[i].x_px + s.panels[i].width_px, s.panels[0].x_px + s.panels[0].width_px);
  }
  ASSERT_EQ(s.labels.size(), 3u);
  EXPECT_EQ(s.labels[0].text, "axial force [N]");
  EXPECT_EQ(s.labels[1].text, "-12.5 compression");
  EXPECT_EQ(s.labels[2].text, "tension +12.5");
}

}  // namespace
}  // namespace ftasim::render
