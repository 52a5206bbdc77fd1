// PNG files of rendered frames through libpng: fast, deterministic bytes, written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/render/frame_sink.h"

namespace ftasim::render {

// The PNG bytes of an RGB8 image: 8-bit RGB, not interlaced, no time or text chunks, so the same
// image always gives the same bytes (with the same zlib). Compressed for speed, not size (the
// level and filter, and what they cost, are in png_file.cpp). Throws RenderOutputError naming
// `name_for_errors` if the image is not width x height x 3 bytes with a positive size.
std::vector<std::uint8_t> encode_png(const Image& image, const std::string& name_for_errors = "png");

// Writes encode_png(image) to `<path>.tmp.<pid>` and renames it into place: a reader sees either
// the old file or the whole new one. The folder must exist (it is not created). Throws
// RenderOutputError "<path>: <problem>", leaving no temporary.
void write_png(const std::string& path, const Image& image);

// Any PNG as RGB8, rows top first: palettes and grey expanded, 16-bit channels scaled to 8 bits,
// alpha dropped (not composited). Throws RenderOutputError "<path>: <problem>".
Image read_png(const std::string& path);

}  // namespace ftasim::render
