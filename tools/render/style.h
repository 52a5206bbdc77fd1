// The renderer's colours and drawn sizes, in one place (docs/rendering.md lists them for readers).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "tools/render/scene.h"

namespace ftasim::render::style {

// Rigid bodies: the members of every module of one body share a colour, so a docking shows
// as colours merging (Tableau 10, muted enough to read against the sky and the ground).
inline constexpr std::array<Rgba, 10> kBodyColours = {{{31, 119, 180, 255},
                                                       {255, 127, 14, 255},
                                                       {44, 160, 44, 255},
                                                       {148, 103, 189, 255},
                                                       {140, 86, 75, 255},
                                                       {23, 190, 207, 255},
                                                       {188, 189, 34, 255},
                                                       {127, 127, 127, 255},
                                                       {227, 119, 194, 255},
                                                       {57, 59, 121, 255}}};
inline Rgba body_colour(int body_id) { return kBodyColours[static_cast<std::size_t>(body_id) % kBodyColours.size()]; }

// A rotor whose speed is not a number the ramp can place (NaN or infinite in the replay, or a
// header without a positive maximum speed): flat mid grey, no colour of the ramp or of failure.
inline constexpr Rgba kUnknownRotor{150, 150, 150, 255};

// Rotor disks by thrust fraction (omega / omega_max)^2 on a viridis-like ramp: dark violet at
// 0, teal at 0.5, yellow at 1. It holds no red, so a failed rotor's red cannot be mistaken.
// Fractions beyond 0..1 (infinity included) are clamped; NaN is kUnknownRotor, so the ramp is
// never indexed out of range.
inline Rgba thrust_colour(double fraction) {
  static constexpr std::array<std::array<double, 3>, 5> kRamp = {
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  if (std::isnan(fraction)) return kUnknownRotor;
  const double f = std::clamp(fraction, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(f));
  const double u = f - i;
  Rgba c{0, 0, 0, 255};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<std::uint8_t>(std::lround((1 - u) * kRamp[i][k] + u * kRamp[i + 1][k]));
  return c;
}
// Whether a rotor's speed can be placed on the ramp: finite, against a finite positive maximum.
inline bool rotor_speed_known(double speed_rad_s, double speed_max_rad_s) {
  return std::isfinite(speed_rad_s) && std::isfinite(speed_max_rad_s) && speed_max_rad_s > 0.0;
}
// A working rotor's colour from its speed and the header's maximum speed.
inline Rgba rotor_colour(double speed_rad_s, double speed_max_rad_s) {
  if (!rotor_speed_known(speed_rad_s, speed_max_rad_s)) return kUnknownRotor;
  const double w = speed_rad_s / speed_max_rad_s;
  return thrust_colour(w * w);  // a finite square, or +infinity (clamped to full thrust)
}
inline constexpr Rgba kFailedRotor{230, 25, 25, 255};    // pure strong red disk...
inline constexpr Rgba kFailedCross{20, 20, 20, 255};     // ...with a black cross over it
inline constexpr Rgba kStuckRotor{190, 40, 200, 255};    // magenta disk with a black bar: held at one speed
inline constexpr Rgba kDegradedRotor{150, 95, 40, 255};  // brown disk with a black bar: reduced thrust
inline constexpr Rgba kUndetectedMark{255, 214, 0, 255}; // the cross or bar yellow: the controller does not know

inline constexpr Rgba kPortOpen{245, 245, 245, 255};      // white
inline constexpr Rgba kPortCaptured{255, 176, 0, 255};    // amber: a capture is pulling it in
inline constexpr Rgba kPortLatched{0, 200, 83, 255};      // green: latched
inline constexpr Rgba kPayload{60, 60, 60, 255};          // dark grey ball at its vertex

inline constexpr Rgba kSky{208, 220, 232, 255};
inline constexpr Rgba kGround{236, 236, 230, 255};
inline constexpr Rgba kGridMinor{170, 170, 165, 255};
inline constexpr Rgba kGridMajor{110, 110, 105, 255};
inline constexpr Rgba kShadow{0, 0, 0, 55};               // alpha at the ground; fades with height

// Obstacles: translucent (alpha 100 of 255, about 0.4 a face, so about 0.63 through a near and
// a far face: a module behind or inside one stays plain to see), lit like the modules, in a
// muted grey-blue stone far from every body colour and signal colour. Their shadow is their
// footprint on the ground with a soft edge, fading with the height of their base as a module's does.
inline constexpr Rgba kObstacle{150, 164, 186, 100};
inline constexpr Rgba kObstacleShadow{0, 0, 0, 60};
// Planned paths: a line in their body's colour, strong ahead of the frame's time (where the body
// is going, which nothing else shows) and faint behind it (where the trail already is).
inline constexpr std::uint8_t kPathAheadAlpha = 230;
inline constexpr std::uint8_t kPathBehindAlpha = 60;

// Event flashes: a translucent ball that grows and fades over kFlashDuration_s.
inline constexpr double kFlashDuration_s = 0.8;
inline constexpr Rgba kFlashCapture{255, 176, 0, 90};     // amber
inline constexpr Rgba kFlashLatch{0, 200, 83, 90};        // green (latch and merge)
inline constexpr Rgba kFlashRelease{120, 120, 255, 90};   // blue (release, back-off)
inline constexpr Rgba kFlashFault{230, 25, 25, 110};      // red

inline constexpr Rgba kOverlayText{255, 255, 255, 255};
inline constexpr Rgba kOverlayPanel{20, 24, 32, 170};

// Drawn sizes. Members are 5 mm tubes; drawn at 2.5x (6 mm radius) so that a 1-assembly at
// 1280x720 shows them 2 to 3 pixels wide, and never thinner than 0.7 pixel at the target's
// distance, so that a level-5 assembly does not break up into sub-pixel noise.
inline constexpr float kMemberRadius_m = 0.006f;
inline constexpr float kMemberRadius_px = 0.7f;
inline constexpr float kPortRadius_m = 0.014f;
inline constexpr float kPortRadius_px = 1.2f;
inline constexpr double kTrail_s = 2.0;  // trail length behind each module

}  // namespace ftasim::render::style
