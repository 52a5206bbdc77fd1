// The diverging blue-white-red ramp of axial forces (compression blue, tension red) and its legend in newtons, shared by the truss picture and the replay's forces layer.
#pragma once

#include "tools/render/scene.h"

namespace ftasim::render {

// -scale_N (and beyond) full blue, 0 white, +scale_N (and beyond) full red; white for a force
// that is not finite or a scale that is not positive.
Rgba force_colour(double force_N, double scale_N);

// The ramp's key on a dark panel: the title "axial force [N]", twenty swatches from -scale_N to
// +scale_N, and the end values, "-X compression" and "tension +X". x0_px, y0_px: where the
// title's line starts (the panel reaches size_px to the left, 2 size_px above, 22 size_px of
// swatches to the right and 3.5 size_px below); size_px the text height.
void add_force_legend(Scene& s, double scale_N, int x0_px, int y0_px, int size_px);

}  // namespace ftasim::render
