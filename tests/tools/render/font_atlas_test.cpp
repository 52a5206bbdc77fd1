// Tests of tools/render/font_atlas and the GL size limits: overlay text of any image size fits the GL's texture, and sizes past the GL's limits are named.
#include "tools/render/font_atlas.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "tools/render/egl_context.h"  // RenderError
#include "tools/render/renderer.h"

namespace ftasim::render {
namespace {

// Every glyph's cell inside the atlas, no two overlapping, and each glyph's coverage within its cell.
void expect_cells_apart(const FontAtlas& a) {
  ASSERT_EQ(a.coverage.size(), static_cast<std::size_t>(a.width) * a.height);
  for (std::size_t i = 0; i < a.glyphs.size(); ++i) {
    const Glyph& g = a.glyphs[i];
    EXPECT_GE(g.x, 0);
    EXPECT_GE(g.y, 0);
    EXPECT_LE(g.x + g.width, a.width) << i;
    EXPECT_LE(g.y + g.height, a.height) << i;
    for (std::size_t j = 0; j < i; ++j) {
      const Glyph& h = a.glyphs[j];
      const bool apart = g.x >= h.x + a.size_px + 2 || h.x >= g.x + a.size_px + 2 || g.y >= h.y + 2 * a.size_px ||
                         h.y >= g.y + 2 * a.size_px;
      EXPECT_TRUE(apart) << "cells of glyphs " << i << " and " << j << " overlap";
    }
  }
}

TEST(FontAtlas, OneRowWhereItFitsAsBefore) {
  // 16 px text (a 720-line frame's overlay): one row of 95 cells of 18 x 32 px.
  const FontAtlas a = make_font_atlas(16, 16384);
  EXPECT_EQ(a.width, 95 * 18);
  EXPECT_EQ(a.height, 32);
  expect_cells_apart(a);
  EXPECT_GT(a.glyph('A').width, 0);
}

TEST(FontAtlas, LargeTextWrapsIntoRowsThatFitTheTextureLimit) {
  // 182 px: the overlay of an 8192-line image; one row would be 17480 px, past llvmpipe's 16384.
  const FontAtlas a = make_font_atlas(182, 16384);
  EXPECT_LE(a.width, 16384);
  EXPECT_LE(a.height, 16384);
  EXPECT_EQ(a.height, 2 * 364);  // two rows
  expect_cells_apart(a);
  // A GLES 3.0 minimum of 2048: still fits, in more rows.
  const FontAtlas b = make_font_atlas(40, 2048);
  EXPECT_LE(b.width, 2048);
  EXPECT_LE(b.height, 2048);
  expect_cells_apart(b);
  // The same glyphs whatever the layout: the bitmap of 'g' is the same in both 182 px atlases.
  const FontAtlas c = make_font_atlas(182, 4096);
  EXPECT_LE(c.width, 4096);
  const Glyph& ga = a.glyph('g');
  const Glyph& gc = c.glyph('g');
  ASSERT_EQ(ga.width, gc.width);
  ASSERT_EQ(ga.height, gc.height);
  for (int y = 0; y < ga.height; ++y)
    for (int x = 0; x < ga.width; ++x)
      ASSERT_EQ(a.coverage[static_cast<std::size_t>(ga.y + y) * a.width + ga.x + x],
                c.coverage[static_cast<std::size_t>(gc.y + y) * c.width + gc.x + x]);
}

TEST(FontAtlas, TextThatCannotFitIsARenderErrorNamingTheLimit) {
  try {
    make_font_atlas(182, 1024);
    ADD_FAILURE() << "no error";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("GL_MAX_TEXTURE_SIZE of 1024 px"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_font_atlas(0), RenderError);
  EXPECT_THROW(make_font_atlas(-3), RenderError);
  EXPECT_THROW(make_font_atlas(100000), RenderError);
}

TEST(GlLimits, SizesPastTheGlsLimitsAreNamed) {
  const GlLimits llvmpipe{16384, 16384, 16384, 16384};
  EXPECT_EQ(image_size_problem(8192, 8192, llvmpipe), std::nullopt);
  EXPECT_EQ(image_size_problem(16384, 16, llvmpipe), std::nullopt);
  EXPECT_NE(image_size_problem(16385, 16, llvmpipe).value_or("").find("at most 16384 x 16384 pixels (GL_MAX_RENDERBUFFER_SIZE)"),
            std::string::npos);
  const GlLimits small_viewport{16384, 8000, 4000, 16384};
  EXPECT_NE(image_size_problem(4096, 4096, small_viewport).value_or("").find("at most 8000 x 4000 pixels (GL_MAX_VIEWPORT_DIMS)"),
            std::string::npos);
  EXPECT_EQ(image_size_problem(8000, 4000, small_viewport), std::nullopt);
  EXPECT_NE(image_size_problem(0, 16, llvmpipe), std::nullopt);
}

}  // namespace
}  // namespace ftasim::render
