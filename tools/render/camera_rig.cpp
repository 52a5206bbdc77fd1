// Where the camera is at each time of a replay: framing from the flight's extent, then a fixed, orbiting, following or top view.
#include "tools/render/camera_rig.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "assembly/tetrahedron.h"
#include "tools/render/replay_values.h"

namespace ftasim::render {
namespace {

constexpr float kFovDeg = 40.0f;
constexpr float kAzimuthDeg = -60.0f;   // the camera sits at -y, a little towards +x: a three-quarter view
constexpr float kElevationDeg = 24.0f;  // above the horizon
constexpr float kPi = std::numbers::pi_v<float>;

// The mean of the drawn module centroids of a frame (replay_values.h), or nothing when none is drawn.
std::optional<Eigen::Vector3f> mean_centroid(const engine::ReplayFrameView& f, int modules) {
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  int n = 0;
  for (int m = 0; m < modules; ++m) {
    if (!module_drawn(f, m)) continue;
    c += module_position(f, m);
    ++n;
  }
  if (n == 0) return std::nullopt;
  return Eigen::Vector3f(c / static_cast<float>(n));
}

}  // namespace

CameraMode camera_mode_of(const std::string& name) {
  if (name == "fixed") return CameraMode::Fixed;
  if (name == "orbit") return CameraMode::Orbit;
  if (name == "follow") return CameraMode::Follow;
  if (name == "top") return CameraMode::Top;
  throw std::invalid_argument("--camera: expected follow, orbit, fixed or top, got '" + name + "'");
}

CameraRig::CameraRig(const engine::ReplayReader& replay, CameraMode mode, double from_s, double to_s, int width_px,
                     int height_px)
    : replay_(replay), mode_(mode), from_s_(from_s), to_s_(to_s),
      aspect_(static_cast<float>(width_px) / static_cast<float>(height_px)) {
  // render_command refuses these with one line first; here they must not become NaN framing.
  if (const auto problem = header_problem(replay.header())) throw std::invalid_argument(replay.path() + ": " + *problem);
  if (width_px < 1 || height_px < 1 || !std::isfinite(from_s) || !std::isfinite(to_s))
    throw std::invalid_argument("CameraRig: an image of at least 1 x 1 pixels and finite times are needed");
  const int M = replay.header().modules;
  const float module_radius =
      static_cast<float>(assembly::circumradius_m(replay.header().module_edge_m));
  // At most 400 frames, evenly spread: enough to find the extent, fast on any replay.
  const std::size_t first = replay.frame_at_time(from_s), last = replay.frame_at_time(to_s);
  const std::size_t stride = std::max<std::size_t>(1, (last - first + 1) / 400);
  // Only drawn modules count: NaN, infinite or far-off centroids would make the box infinite.
  // With none drawn anywhere the camera frames one module's room about centre_ (sky and ground).
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
  float spread = 0.0f;
  bool any = false;
  for (std::size_t i = first; i <= last; i += stride) {
    const engine::ReplayFrameView f = replay.frame(i);
    const std::optional<Eigen::Vector3f> mean = mean_centroid(f, M);
    if (!mean) continue;
    any = true;
    for (int m = 0; m < M; ++m) {
      if (!module_drawn(f, m)) continue;
      const Eigen::Vector3f p = module_position(f, m);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      spread = std::max(spread, (p - *mean).norm());
    }
  }
  if (!any) lo = hi = centre_;
  lo.array() -= module_radius;
  hi.array() += module_radius;
  // The obstacles the modules fly among are part of the picture (not for follow, which frames
  // the modules' spread about their mean).
  if (mode != CameraMode::Follow) {
    for (const engine::ReplayObstacle& o : replay.header().obstacles) {
      if (!obstacle_drawn(o)) continue;
      const Eigen::Vector3f c(static_cast<float>(o.centre_m[0]), static_cast<float>(o.centre_m[1]),
                              static_cast<float>(o.centre_m[2]));
      const Eigen::Vector3f half = obstacle_half_extent(o);
      lo = lo.cwiseMin(c - half);
      hi = hi.cwiseMax(c + half);
    }
  }
  centre_ = 0.5f * (lo + hi);
  radius_m_ = std::max(0.5f * (hi - lo).norm(), 2.0f * module_radius);
  if (mode == CameraMode::Follow) radius_m_ = std::max(spread + 2.0f * module_radius, 2.0f * module_radius);
  // Fit the sphere in the narrower of the two fields of view, with a margin.
  const float half_v = 0.5f * kFovDeg * kPi / 180.0f;
  const float half_h = std::atan(std::tan(half_v) * aspect_);
  distance_m_ = 1.05f * radius_m_ / std::sin(std::min(half_v, half_h));
  ground_half_extent_m_ = std::max(10.0f, 3.0f * distance_m_ + centre_.head<2>().norm());
  pixel_m_ = 2.0f * distance_m_ * std::tan(half_v) / static_cast<float>(height_px);
}

Camera CameraRig::at(double t_s) const {
  Camera c;
  c.vertical_fov_deg = kFovDeg;
  c.near_m = std::max(0.01f, 0.02f * distance_m_);
  c.far_m = 4.0f * distance_m_ + 2.0f * ground_half_extent_m_;
  Eigen::Vector3f target = centre_;
  if (mode_ == CameraMode::Follow) {
    // The mean over +-0.25 s, so the view glides instead of shaking with the modules.
    const double half = 0.25;
    const std::size_t a = replay_.frame_at_time(t_s - half), b = replay_.frame_at_time(t_s + half);
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    int n = 0;
    for (std::size_t i = a; i <= b; ++i) {
      if (const auto mean = mean_centroid(replay_.frame(i), replay_.header().modules)) {
        sum += *mean;
        ++n;
      }
    }
    if (n > 0) target = sum / static_cast<float>(n);  // none drawn nearby: the framed centre
  }
  float azimuth = kAzimuthDeg;
  if (mode_ == CameraMode::Orbit) {
    // One turn over the rendered interval, but never faster than a turn in 20 s.
    const double span = std::max(to_s_ - from_s_, 20.0);
    azimuth += static_cast<float>(360.0 * (t_s - from_s_) / span);
  }
  if (mode_ == CameraMode::Top) {
    c.target = target;
    c.eye = target + Eigen::Vector3f(0, 0, distance_m_);
    c.up = Eigen::Vector3f::UnitY();
    return c;
  }
  const float az = azimuth * kPi / 180.0f, el = kElevationDeg * kPi / 180.0f;
  const Eigen::Vector3f direction(std::cos(el) * std::sin(-az), -std::cos(el) * std::cos(az), std::sin(el));
  c.target = target;
  c.eye = target + distance_m_ * direction;
  c.up = Eigen::Vector3f::UnitZ();
  return c;
}

}  // namespace ftasim::render
