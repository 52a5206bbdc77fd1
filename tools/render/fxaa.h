// FXAA on a read-back RGB8 image, on the CPU: the anti-aliasing pass that costs least on a software rasteriser.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace ftasim::render {

// Lottes' FXAA ("3.11 console" recipe): per pixel, the luma range of the pixel and its four
// diagonal neighbours decides whether it is on an edge; on an edge, the direction along it comes
// from the neighbours' luma differences and the pixel becomes a blend of two or four bilinear
// samples along it, the longer blend unless that leaves the local luma range. Flat regions are
// copied unchanged, and so is every pixel whose `keep` byte is non-zero (overlay text, which
// must stay sharp; `keep` is width x height bytes, or empty). `in` and `out` are width x height
// x 3 bytes, rows top first, and must not overlap. Deterministic: the result does not depend on
// the thread count.
//
// Why on the CPU: on llvmpipe a full-screen GL pass that only copies a 1280x720 render target
// through a texture costs about 13 ms (the target is resolved and re-read through the texture
// sampler), and the filter itself 7 ms more; this loop over the read-back bytes costs a few ms.
void fxaa(std::span<const std::uint8_t> in, std::span<std::uint8_t> out, int width, int height,
          std::span<const std::uint8_t> keep = {});

}  // namespace ftasim::render
