// A truss drawn with its members coloured by axial force (blue compression, white, red tension) and a legend in newtons: the static structural picture of `ftasim analyze truss --render`.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/render/force_ramp.h"
#include "tools/render/scene.h"

namespace ftasim::render {

// The truss standing on the ground (its lowest joint at z = 0), seen from a raised three-quarter
// view that frames it whole, each member a tube in its force's colour, each joint a small grey
// ball, with `title` in the top-left panel and the ramp's legend (its end values the largest
// force in either sense) in the bottom right.
Scene truss_scene(const std::vector<Eigen::Vector3d>& nodes_m, const std::vector<std::array<int, 2>>& bars,
                  const std::vector<double>& axial_force_N, const std::string& title, int width_px, int height_px);

}  // namespace ftasim::render
