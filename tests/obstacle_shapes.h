// Obstacles the tests place (scenario::Obstacle, engine/scenario.h): a box and a vertical cylinder by their defining numbers.
#pragma once

#include <array>

#include "engine/scenario.h"

namespace ftasim::testing {

inline scenario::Obstacle box(std::array<double, 3> centre_m, std::array<double, 3> size_m, double yaw_deg = 0.0) {
  scenario::Obstacle o;
  o.shape = scenario::ObstacleShape::Box;
  o.centre_m = centre_m;
  o.size_m = size_m;
  o.yaw_deg = yaw_deg;
  return o;
}

inline scenario::Obstacle cylinder(std::array<double, 3> centre_m, double radius_m, double height_m) {
  scenario::Obstacle o;
  o.shape = scenario::ObstacleShape::Cylinder;
  o.centre_m = centre_m;
  o.radius_m = radius_m;
  o.height_m = height_m;
  return o;
}

}  // namespace ftasim::testing
