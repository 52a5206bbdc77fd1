// Turns one instant of a replay into a Scene, layer by layer: ground, obstacles, modules (by body or by member force), rotors, ports, payloads, trails, planned paths, flashes, overlay.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/replay_file.h"
#include "tools/render/camera_rig.h"
#include "tools/render/scene.h"

namespace ftasim::render {

struct SceneOptions {
  bool legend = false;   // a key to the colours in the bottom-right corner
  bool overlay = true;   // time, level reached, rotors failed, status in the top-left corner
  bool trails = true;
  bool flashes = true;
  bool obstacles = true;      // the header's obstacles, translucent, with their shadows
  bool planned_paths = true;  // the header's planned paths, strong ahead of the frame's time
  // The forces layer: the members of each module whose frame has all 24 member forces finite
  // coloured by axial force on the blue-white-red ramp (force_ramp.h), with the ramp's legend;
  // the replay must hold member forces (ReplayReader::has_member_forces).
  bool member_forces = false;
  // The ramp's ends, +-force_scale_N [N] when positive; otherwise the largest finite |force| of
  // the whole replay, so that a colour means the same force in every frame of a video.
  double force_scale_N = 0.0;
};

// A port (one module vertex) as drawn.
enum class PortState { Open, Captured, Latched };

// Holds what every frame shares (a module's members, corners and rotors in its own frame, the
// events with where they happened, the obstacles and planned paths of the header as drawn);
// build() fills a Scene for one instant. A later overlay is one more add_* layer writing into
// the same batches, as the member forces colour the members add_modules writes.
// A module whose pose is not drawn (module_drawn, replay_values.h: NaN, infinite, beyond 100 km,
// a zero quaternion) is left out of every layer; every number put in the Scene is finite.
// Throws std::invalid_argument for a header that cannot be drawn (header_problem), and for the
// forces layer asked of a replay without member forces.
class ReplayScene {
 public:
  ReplayScene(const engine::ReplayReader& replay, const CameraRig& rig, const SceneOptions& options, int width_px,
              int height_px);

  // The scene at time t_s (drawn from the last frame at or before it).
  void build(double t_s, Scene& out);

  // For tests: the state of each module's four ports at a frame, module-major (4 m + k - 1);
  // Open for the ports of a module that is not drawn.
  std::vector<PortState> port_states(std::size_t frame) const;
  // For tests and the overlay: the largest rigid body's module count at a frame.
  int largest_body_modules(std::size_t frame) const;
  // The forces layer's ramp ends [N] (SceneOptions::force_scale_N, or the replay's largest |force|); 0 without the layer.
  double force_scale_N() const { return force_scale_N_; }

 private:
  struct Event {
    double t_s;
    std::string type;
    Eigen::Vector3f centre;
    float radius_m;
  };
  struct Pose {
    Eigen::Vector3f p;
    Eigen::Matrix3f R;
    bool drawn = true;  // module_drawn (replay_values.h): false for a NaN, infinite or far-off pose
  };

  void poses_of(const engine::ReplayFrameView& f, std::vector<Pose>& out) const;
  void add_ground(Scene& s) const;
  void add_modules(std::size_t frame, const engine::ReplayFrameView& f, Scene& s) const;
  void add_rotors(const engine::ReplayFrameView& f, Scene& s) const;
  void add_ports(const engine::ReplayFrameView& f, Scene& s);
  // Each module's four corners in the world (4 m + k - 1) and their port states.
  void ports_of(const engine::ReplayFrameView& f, const std::vector<Pose>& poses, std::vector<Eigen::Vector3f>& corner,
                std::vector<PortState>& state) const;
  struct BodyCount {
    int largest = 0;  // modules in the largest rigid body
    int bodies = 0;
  };
  static BodyCount body_count(const engine::ReplayFrameView& f);
  float grid_spacing_m() const;
  void add_payloads(Scene& s) const;
  void add_shadows(Scene& s) const;
  void add_obstacles(Scene& s) const;
  void add_planned_paths(double t_s, Scene& s) const;
  void add_trails(double t_s, std::size_t frame, Scene& s);
  void add_flashes(double t_s, Scene& s) const;
  void add_overlay(std::size_t frame, const engine::ReplayFrameView& f, Scene& s) const;
  int add_legend(Scene& s) const;  // returns the top of its panel [px]
  void add_force_legend(int bottom_px, Scene& s) const;
  // What the frame being built leaves out or cannot colour, for the overlay and the legend.
  struct Unknowns {
    int modules_not_drawn = 0;  // poses NaN, infinite or beyond kDrawableRange_m (replay_values.h)
    int rotor_speeds = 0;       // working rotors of drawn modules whose speed has no colour on the ramp
  };
  Unknowns unknowns_of(const engine::ReplayFrameView& f) const;
  // Pairs of body ids with a capture in progress at time t_s (capture seen, no latch or release yet).
  std::vector<std::pair<int, int>> captures_at(double t_s) const;

  const engine::ReplayReader& replay_;
  const CameraRig& rig_;
  SceneOptions options_;
  int width_px_, height_px_;
  int modules_;
  float module_radius_m_;
  // One module's 24 members in the module frame, member 6 s + e edge e of submodule s: the order
  // of assembly::module_set_truss, which the replay's member forces follow.
  std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> members_M_;
  std::array<Eigen::Vector3f, 4> corners_M_;                            // its vertices p_1..p_4 (the ports)
  std::array<Eigen::Vector3f, 4> hubs_M_, axes_M_;
  std::vector<Event> events_;
  // The header's obstacles that can be drawn (within kDrawableRange_m), and their shadows'
  // triangles: neither changes from frame to frame, so both are made once.
  std::vector<Box> obstacle_boxes_;
  std::vector<Cylinder> obstacle_cylinders_;
  std::vector<LineVertex> obstacle_shadows_;
  struct PathPoint {
    double t_s;
    Eigen::Vector3f p;
    bool drawn;  // within kDrawableRange_m: a segment is drawn between two drawn points
  };
  struct Path {
    Rgba colour;  // its body's
    std::vector<PathPoint> points;
  };
  std::vector<Path> paths_;
  std::vector<Pose> poses_;  // this frame's, reused
  std::vector<Eigen::Vector3f> trail_from_;  // reused by add_trails
  std::vector<char> trail_drawn_;
  std::vector<Eigen::Vector3f> port_corners_;  // reused by add_ports
  std::vector<PortState> port_states_;
  Unknowns unknowns_;  // of the frame being built
  // The fault kinds the replay's `fault` events name (for the legend: only those it shows).
  bool faults_stuck_ = false, faults_degraded_ = false, faults_undetected_ = false;
  float member_radius_m_, port_radius_m_;
  double force_scale_N_ = 0.0;
};

}  // namespace ftasim::render
