// Printable ASCII rasterised once by FreeType into one coverage bitmap (FreeType: a real font's hinting and anti-aliasing).
#include "tools/render/font_atlas.h"

#include <algorithm>

#include <fmt/format.h>

#include <ft2build.h>
#include FT_FREETYPE_H

#include "tools/render/egl_context.h"

namespace ftasim::render {

int FontAtlas::text_width_px(const std::string& text) const {
  int w = 0;
  for (char c : text) w += glyph(c).advance;
  return w;
}

FontAtlas make_font_atlas(int size_px, int max_texture_px, const std::string& font_path) {
  if (size_px < 1 || size_px > 4096) throw RenderError(fmt::format("overlay text of {} px: expected 1 to 4096", size_px));
  // Cells as wide as the widest glyph, in rows of as many as the GL's texture size takes.
  const int cell_w = size_px + 2, cell_h = size_px * 2;
  const int columns = std::clamp(max_texture_px / cell_w, 1, 95);
  const int rows = (95 + columns - 1) / columns;
  if (cell_w > max_texture_px || rows * cell_h > max_texture_px) {
    throw RenderError(fmt::format("overlay text of {} px needs a font texture larger than this OpenGL's "
                                  "GL_MAX_TEXTURE_SIZE of {} px; render a smaller image",
                                  size_px, max_texture_px));
  }
  FT_Library library = nullptr;
  if (FT_Init_FreeType(&library) != 0) throw RenderError("FreeType could not start");
  FT_Face face = nullptr;
  if (FT_New_Face(library, font_path.c_str(), 0, &face) != 0) {
    FT_Done_FreeType(library);
    throw RenderError(font_path + ": the overlay font cannot be read (install Debian's fonts-dejavu-core)");
  }
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size_px));

  FontAtlas atlas;
  atlas.size_px = size_px;
  atlas.line_height_px = static_cast<int>(face->size->metrics.height >> 6);
  atlas.width = cell_w * columns;
  atlas.height = cell_h * rows;
  atlas.coverage.assign(static_cast<std::size_t>(atlas.width) * atlas.height, 0);
  for (int i = 0; i < 95; ++i) {
    if (FT_Load_Char(face, static_cast<FT_ULong>(32 + i), FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = face->glyph;
    Glyph& out = atlas.glyphs[static_cast<std::size_t>(i)];
    out.x = (i % columns) * cell_w;
    out.y = (i / columns) * cell_h;
    out.width = std::min(static_cast<int>(g->bitmap.width), cell_w);
    out.height = std::min(static_cast<int>(g->bitmap.rows), cell_h);
    out.bearing_x = g->bitmap_left;
    out.bearing_y = g->bitmap_top;
    out.advance = static_cast<int>(g->advance.x >> 6);
    for (int r = 0; r < out.height; ++r) {
      for (int c = 0; c < out.width; ++c) {
        atlas.coverage[static_cast<std::size_t>(out.y + r) * atlas.width + out.x + c] =
            g->bitmap.buffer[r * g->bitmap.pitch + c];
      }
    }
  }
  FT_Done_Face(face);
  FT_Done_FreeType(library);
  return atlas;
}

}  // namespace ftasim::render
