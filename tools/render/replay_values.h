// Which of a replay's values the renderer draws: NaN, infinities, huge numbers and zero quaternions are left out, never computed with (poses, path points, obstacles).
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "engine/replay_file.h"

namespace ftasim::render {

// Positions farther than this from the origin on any axis are not drawn: float32 (the replay's
// and the GPU's precision) holds a module's 6 mm members to better than a centimetre up to here,
// and a flight that got farther has diverged. Framing, grid and depth range stay finite with it.
inline constexpr float kDrawableRange_m = 1e5f;

// Whether module m of frame f is drawn: its centroid finite and within kDrawableRange_m, its
// quaternion finite and not zero (any other length is normalised). Every layer and the camera's
// framing use this one test, so a module is either drawn whole or not at all.
bool module_drawn(const engine::ReplayFrameView& f, int m);

// Module m's centroid in frame f (valid only where module_drawn).
inline Eigen::Vector3f module_position(const engine::ReplayFrameView& f, int m) {
  const float* q = &f.module_pose[7 * static_cast<std::size_t>(m)];
  return {q[0], q[1], q[2]};
}

// The rotation of module m in frame f (valid only where module_drawn): the quaternion
// normalised, scaled first where its squared length would overflow or underflow a float
// (1e38 or 1e-30 components), so any finite non-zero quaternion gives a rotation.
Eigen::Matrix3f module_rotation(const engine::ReplayFrameView& f, int m);

// Whether a point of the header (a planned path's) is drawn: each coordinate within
// kDrawableRange_m, as a module's centroid (NaN is not).
bool point_drawn(const std::array<double, 3>& p_m);
// Whether an obstacle of the header is drawn: its centre a drawn point, its sizes (full lengths,
// radius, height) at most kDrawableRange_m. A replay file may hold any finite number there; an
// obstacle that is not drawn is left out of the obstacle layer and of the camera's framing.
bool obstacle_drawn(const engine::ReplayObstacle& o);
// Half the lengths of the world-axis box that holds a drawn obstacle (a turned box's corners, a
// cylinder's radius and half its height), about its centre.
Eigen::Vector3f obstacle_half_extent(const engine::ReplayObstacle& o);

// Why a replay's header cannot be drawn, in words that follow "<replay>: ", or nothing when it
// can: the module's edges must be more than 0 and at most 100 m (the submodule's at most the
// module's), the rotor radius and hubs within 100 m, the rotor axes finite and at most 1000 long.
// A replay file may hold any finite number there; these are the sizes a camera can frame.
std::optional<std::string> header_problem(const engine::ReplayHeader& header);

}  // namespace ftasim::render
