// Where the camera is at each time of a replay: fixed, orbiting, following or looking down, framed to hold the whole flight.
#pragma once

#include <string>

#include "engine/replay_file.h"
#include "tools/render/scene.h"

namespace ftasim::render {

enum class CameraMode { Fixed, Orbit, Follow, Top };
CameraMode camera_mode_of(const std::string& name);  // "fixed", "orbit", "follow", "top"; throws std::invalid_argument

// Framing computed once from the frames between from_s and to_s, so the camera never zooms
// in and out with the modules' motion: the box that holds every module centroid there (padded by a
// module's size) and every obstacle of the header for fixed, orbit and top; the largest spread of the modules about their mean for follow.
// Only modules that are drawn count (module_drawn, replay_values.h); with none drawn at all the
// camera frames an empty module's room about (0, 0, 1). Throws std::invalid_argument for a
// header that cannot be drawn (header_problem), an empty image or non-finite times.
class CameraRig {
 public:
  CameraRig(const engine::ReplayReader& replay, CameraMode mode, double from_s, double to_s, int width_px, int height_px);
  Camera at(double t_s) const;

  float ground_half_extent_m() const { return ground_half_extent_m_; }
  // How many metres one pixel spans at the framed target's distance (for minimum drawn sizes).
  float pixel_m() const { return pixel_m_; }

 private:
  const engine::ReplayReader& replay_;
  CameraMode mode_;
  double from_s_, to_s_;
  float aspect_;
  Eigen::Vector3f centre_{0, 0, 1};
  float radius_m_ = 1.0f;     // of the sphere to keep in view
  float distance_m_ = 3.0f;   // eye to target
  float ground_half_extent_m_ = 10.0f;
  float pixel_m_ = 0.001f;
};

}  // namespace ftasim::render
