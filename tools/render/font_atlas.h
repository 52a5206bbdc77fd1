// Printable ASCII rasterised once by FreeType into one coverage bitmap, for the renderer's overlay text.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ftasim::render {

// DejaVu Sans Mono from Debian's fonts-dejavu-core: monospaced, so overlay columns line up.
inline constexpr const char* kOverlayFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf";

struct Glyph {
  int x = 0, y = 0, width = 0, height = 0;  // in the atlas [px]
  int bearing_x = 0, bearing_y = 0;         // pen to the bitmap's left and top edges [px]
  int advance = 0;                          // pen advance [px]
};

// Characters 32..126; anything else draws as '?'.
struct FontAtlas {
  int size_px = 0;
  int line_height_px = 0;
  int width = 0, height = 0;
  std::vector<std::uint8_t> coverage;  // width x height, rows top first
  std::array<Glyph, 95> glyphs{};

  const Glyph& glyph(char c) const {
    const int i = (c >= 32 && c <= 126) ? c - 32 : '?' - 32;
    return glyphs[static_cast<std::size_t>(i)];
  }
  int text_width_px(const std::string& text) const;
};

// The 95 cells lie in one row where that row fits in max_texture_px (the GL's
// GL_MAX_TEXTURE_SIZE), else in as many rows as it takes: at 1280x720 one row of 18 px cells,
// at a height of 8192 px (182 px text) two rows on llvmpipe's 16384 px limit.
// Throws RenderError naming the font file when it cannot be read (install fonts-dejavu-core),
// and when size_px is not 1 to 4096 or the atlas cannot fit in max_texture_px either way.
FontAtlas make_font_atlas(int size_px, int max_texture_px = 16384, const std::string& font_path = kOverlayFontPath);

}  // namespace ftasim::render
