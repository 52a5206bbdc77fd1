// Turns one instant of a replay into a Scene, layer by layer (colours and sizes: style.h).
#include "tools/render/replay_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <span>

#include <fmt/format.h>

#include "assembly/tetrahedron.h"
#include "assembly/truss.h"
#include "engine/printable_text.h"
#include "tools/render/force_ramp.h"
#include "tools/render/replay_values.h"
#include "tools/render/style.h"

namespace ftasim::render {
namespace {

Eigen::Vector3f to_f(const std::array<double, 3>& v) {
  return Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

// Two corners closer than this are one latched joint; a latch leaves them within the latch
// gap (5 mm by default) before the correction, exactly together after it.
constexpr float kLatchedJoint_m = 0.01f;
// Corners of two bodies in a capture, closer than this, are the ports being pulled together
// (the capture envelope's 3 cm gap and 3 cm lateral misalignment: at most about 4.3 cm).
constexpr float kCapturedJoint_m = 0.06f;

Rgba flash_colour(const std::string& type) {
  if (type == "capture") return style::kFlashCapture;
  if (type == "latch" || type == "merge") return style::kFlashLatch;
  if (type == "release" || type == "backed_off") return style::kFlashRelease;
  return style::kFlashFault;
}

// A time for the overlay: to the hundredth, or in six digits where that would be dozens of
// digits (a replay may hold frame times up to 1e308 s).
std::string seconds_text(double t_s) {
  return std::abs(t_s) < 1e6 ? fmt::format("{:.2f}", t_s) : fmt::format("{:.6g}", t_s);
}

bool flashes_for(const std::string& type) {
  return type == "capture" || type == "latch" || type == "release" || type == "backed_off" || type == "fault";
}

// Half an obstacle's height.
double half_height_m(const engine::ReplayObstacle& o) {
  return 0.5 * (o.shape == engine::ReplayObstacleShape::Box ? o.size_m[2] : o.height_m);
}

// An obstacle's shadow: its footprint (a convex outline, counter-clockwise) on the ground in
// `colour`, and around it a band soft_m wide fading to nothing, as triangles. One polygon, so
// its parts never overlap and darken each other.
void footprint_shadow(const std::vector<Eigen::Vector2f>& outline, float soft_m, const Rgba& colour,
                      std::vector<LineVertex>& out) {
  constexpr float kZ = 0.001f;  // as the modules' shadows: just above the ground, which is drawn pushed back
  const std::size_t n = outline.size();
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  for (const auto& v : outline) centre += v;
  centre /= static_cast<float>(n);
  Rgba clear = colour;
  clear[3] = 0;
  const auto at = [&](const Eigen::Vector2f& q) { return Eigen::Vector3f(q.x(), q.y(), kZ); };
  const auto outward = [](const Eigen::Vector2f& e) { return Eigen::Vector2f(e.y(), -e.x()).normalized(); };
  std::vector<Eigen::Vector2f> outer(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2f& v = outline[i];
    const Eigen::Vector2f n0 = outward(v - outline[(i + n - 1) % n]), n1 = outward(outline[(i + 1) % n] - v);
    // The mitre: soft_m from both edges (bounded where an outline folds back on itself, a box
    // or cylinder of sizes float32 cannot tell from zero).
    outer[i] = v + soft_m * (n0 + n1) / std::max(1.0f + n0.dot(n1), 1e-3f);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    out.insert(out.end(), {{at(centre), colour}, {at(outline[i]), colour}, {at(outline[j]), colour}});
    out.insert(out.end(), {{at(outline[i]), colour}, {at(outer[j]), clear}, {at(outline[j]), colour}});
    out.insert(out.end(), {{at(outline[i]), colour}, {at(outer[i]), clear}, {at(outer[j]), clear}});
  }
}

}  // namespace

ReplayScene::ReplayScene(const engine::ReplayReader& replay, const CameraRig& rig, const SceneOptions& options,
                         int width_px, int height_px)
    : replay_(replay), rig_(rig), options_(options), width_px_(width_px), height_px_(height_px),
      modules_(replay.header().modules) {
  const auto& h = replay.header();
  if (const auto problem = header_problem(h)) throw std::invalid_argument(replay.path() + ": " + *problem);
  module_radius_m_ = static_cast<float>(assembly::circumradius_m(h.module_edge_m));
  // One module is the level-0 truss: its 24 members (the submodules' edges) about its centroid.
  const assembly::Truss truss = assembly::assembly_truss(h.submodule_edge_m, 0);
  for (const auto& m : truss.members) {
    members_M_.emplace_back(truss.joints_m[static_cast<std::size_t>(m[0])].cast<float>(),
                            truss.joints_m[static_cast<std::size_t>(m[1])].cast<float>());
  }
  if (members_M_.size() != static_cast<std::size_t>(engine::kMembersPerModule))
    throw std::logic_error(fmt::format("a module's truss has {} members, the replay's member forces {}",
                                       members_M_.size(), engine::kMembersPerModule));
  if (options_.member_forces) {
    if (!replay.has_member_forces())
      throw std::invalid_argument(replay.path() + ": the replay holds no member forces to draw");
    force_scale_N_ = options_.force_scale_N > 0.0 && std::isfinite(options_.force_scale_N)
                         ? options_.force_scale_N
                         : replay.largest_member_force_N().value_or(0.0);
  }
  for (int k = 0; k < 4; ++k) {
    corners_M_[k] = (module_radius_m_ * assembly::vertex_directions()[static_cast<std::size_t>(k)]).cast<float>();
    hubs_M_[k] = to_f(h.rotor_hub_m[static_cast<std::size_t>(k)]);
    axes_M_[k] = to_f(h.rotor_axis[static_cast<std::size_t>(k)]).normalized();
  }
  member_radius_m_ = std::max(style::kMemberRadius_m, style::kMemberRadius_px * rig.pixel_m());
  port_radius_m_ = std::max(style::kPortRadius_m, style::kPortRadius_px * rig.pixel_m());

  // Obstacles and planned paths come from the header alone (no scenario is needed to draw
  // them); a number beyond kDrawableRange_m leaves out that obstacle or that path's point
  // (obstacle_drawn, point_drawn: replay_values.h).
  for (const engine::ReplayObstacle& o : h.obstacles) {
    if (!obstacle_drawn(o)) continue;
    const Eigen::Vector3f c = to_f(o.centre_m);
    const auto half_height = static_cast<float>(half_height_m(o));
    std::vector<Eigen::Vector2f> outline;
    float half_width = 0.0f;  // the footprint's smaller half extent
    if (o.shape == engine::ReplayObstacleShape::Box) {
      const double yaw_rad = std::fmod(o.yaw_deg, 360.0) * std::numbers::pi / 180.0;
      const Eigen::Vector3f half = 0.5f * to_f(o.size_m);
      obstacle_boxes_.push_back({c, half, static_cast<float>(yaw_rad), style::kObstacle});
      const Eigen::Rotation2Df turn(static_cast<float>(yaw_rad));
      for (const auto& [x, y] : std::array<std::pair<float, float>, 4>{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}})
        outline.push_back(c.head<2>() + turn * Eigen::Vector2f(x * half.x(), y * half.y()));
      half_width = std::min(half.x(), half.y());
    } else {
      const auto r = static_cast<float>(o.radius_m);
      obstacle_cylinders_.push_back({c - Eigen::Vector3f(0, 0, half_height), c + Eigen::Vector3f(0, 0, half_height), r,
                                     style::kObstacle});
      for (int i = 0; i < kCylinderSides; ++i) {
        const float a = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / kCylinderSides;
        outline.push_back(c.head<2>() + r * Eigen::Vector2f(std::cos(a), std::sin(a)));
      }
      half_width = r;
    }
    // Fading with the height of its base as a module's shadow does; none for one under the ground.
    const float base_m = c.z() - half_height;
    if (c.z() + half_height <= 0.0f) continue;
    Rgba shade = style::kObstacleShadow;
    shade[3] = static_cast<std::uint8_t>(std::lround(shade[3] * std::clamp(1.0f - std::max(base_m, 0.0f) / 12.0f, 0.15f, 1.0f)));
    // The soft band: half the footprint's smaller half extent, 8 to 60 cm, so that an obstacle
    // standing on the ground shows a soft dark rim at its foot.
    footprint_shadow(outline, std::clamp(0.5f * half_width, 0.08f, 0.6f), shade, obstacle_shadows_);
  }
  for (const engine::ReplayPlannedPath& p : h.planned_paths) {
    Path path{style::body_colour(p.body), {}};
    for (std::size_t k = 0; k < p.t_s.size(); ++k) {
      const bool ok = point_drawn(p.points_m[k]);
      path.points.push_back({p.t_s[k], ok ? to_f(p.points_m[k]) : Eigen::Vector3f::Zero(), ok});
    }
    paths_.push_back(std::move(path));
  }

  for (const engine::ReplayEvent& e : replay.events()) {
    if (e.type != "fault") continue;
    const auto word = [&](const char* key) {
      return e.data.contains(key) && e.data[key].is_string() ? e.data[key].get<std::string>() : std::string();
    };
    faults_stuck_ = faults_stuck_ || word("mode") == "stuck";
    faults_degraded_ = faults_degraded_ || word("mode") == "degraded";
    faults_undetected_ = faults_undetected_ || word("detection") != "immediate";
  }
  // Where each event happened: the modules it names (or those of the bodies it names) at its frame.
  for (const engine::ReplayEvent& e : replay.events()) {
    if (!flashes_for(e.type) || replay.frame_count() == 0) continue;
    const engine::ReplayFrameView f = replay.frame(replay.frame_at_time(e.t_s));
    std::vector<int> bodies;
    if (e.data.contains("bodies") && e.data["bodies"].is_array()) {
      for (const auto& b : e.data["bodies"]) {
        if (b.is_number_integer()) bodies.push_back(b.get<int>());
      }
    }
    if (e.data.contains("body") && e.data["body"].is_number_integer()) bodies.push_back(e.data["body"].get<int>());
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    int n = 0;
    if (e.type == "fault" && e.data.contains("module") && e.data["module"].is_number_integer()) {
      const int m = e.data["module"].get<int>();
      if (m >= 0 && m < modules_ && module_drawn(f, m)) {
        sum = module_position(f, m);
        n = 1;
      }
    }
    if (n == 0) {
      for (int m = 0; m < modules_; ++m) {
        if (std::find(bodies.begin(), bodies.end(), static_cast<int>(f.module_body[m])) == bodies.end()) continue;
        if (!module_drawn(f, m)) continue;  // where it is not known, no flash
        sum += module_position(f, m);
        ++n;
      }
    }
    if (n == 0) continue;
    events_.push_back({e.t_s, e.type, sum / static_cast<float>(n), module_radius_m_ * (n > 1 ? 1.5f : 1.0f)});
  }
}

void ReplayScene::poses_of(const engine::ReplayFrameView& f, std::vector<Pose>& out) const {
  out.resize(static_cast<std::size_t>(modules_));
  for (int m = 0; m < modules_; ++m) {
    Pose& pose = out[static_cast<std::size_t>(m)];
    pose.drawn = module_drawn(f, m);
    // An undrawn module's numbers are never used; these keep them out of any arithmetic anyway.
    pose.p = pose.drawn ? module_position(f, m) : Eigen::Vector3f::Zero();
    pose.R = pose.drawn ? module_rotation(f, m) : Eigen::Matrix3f::Identity();
  }
}

void ReplayScene::build(double t_s, Scene& s) {
  s.clear();
  const std::size_t frame = replay_.frame_at_time(t_s);
  const engine::ReplayFrameView f = replay_.frame(frame);
  s.camera = rig_.at(t_s);
  s.background = style::kSky;
  s.ground = style::kGround;
  s.ground_half_extent_m = rig_.ground_half_extent_m();
  s.coarse = member_radius_m_ < 1.0f * rig_.pixel_m();  // members under two pixels wide
  poses_of(f, poses_);
  unknowns_ = unknowns_of(f);
  add_ground(s);
  add_shadows(s);
  if (options_.obstacles) add_obstacles(s);
  add_modules(frame, f, s);
  add_rotors(f, s);
  add_ports(f, s);
  add_payloads(s);
  if (options_.trails) add_trails(t_s, frame, s);
  if (options_.planned_paths) add_planned_paths(t_s, s);
  if (options_.flashes) add_flashes(t_s, s);
  if (options_.overlay) add_overlay(frame, f, s);
  // The force ramp's key is part of its layer; above the colour key when there is one.
  const int key_top_px = options_.legend ? add_legend(s) : height_px_;
  if (options_.member_forces) add_force_legend(key_top_px, s);
}

ReplayScene::Unknowns ReplayScene::unknowns_of(const engine::ReplayFrameView& f) const {
  Unknowns u;
  const double speed_max = replay_.header().rotor_speed_max_rad_s;
  for (int m = 0; m < modules_; ++m) {
    if (!poses_[static_cast<std::size_t>(m)].drawn) {
      ++u.modules_not_drawn;
      continue;
    }
    for (int k = 0; k < 4; ++k) {
      const auto i = static_cast<std::size_t>(4 * m + k);
      if (!(f.rotor_flags[i] & engine::kRotorFailed) && !style::rotor_speed_known(f.rotor_speed_rad_s[i], speed_max))
        ++u.rotor_speeds;
    }
  }
  return u;
}

float ReplayScene::grid_spacing_m() const {
  // 1 m, or the least power of ten that draws at most 60 lines across the view's height (10 m
  // for a level-5 assembly's view; more only for views of kilometres, whose grid stays a few
  // hundred lines and not millions).
  const float span_m = rig_.pixel_m() * static_cast<float>(height_px_);
  float spacing = 1.0f;
  while (span_m > 60.0f * spacing && spacing < 1e9f) spacing *= 10.0f;
  return spacing;
}

void ReplayScene::add_ground(Scene& s) const {
  const float extent = s.ground_half_extent_m;
  const float spacing = grid_spacing_m();
  const int n = static_cast<int>(std::floor(extent / spacing));
  // Lines fade out between one and three camera distances from the target (horizontally), so the
  // far grid does not crowd into moire at the horizon: each line is drawn in pieces of
  // `piece` metres whose ends carry their own alpha.
  const Eigen::Vector2f centre = s.camera.target.head<2>();
  const float near_m = (s.camera.eye - s.camera.target).norm(), far_m = 3.0f * near_m;
  const int pieces = 40;
  const float piece = 2.0f * extent / pieces;
  auto faded = [&](Rgba c, float x, float y) {
    const float d = (Eigen::Vector2f(x, y) - centre).norm();
    c[3] = static_cast<std::uint8_t>(std::lround(c[3] * std::clamp((far_m - d) / (far_m - near_m), 0.0f, 1.0f)));
    return c;
  };
  // Lines farther than far_m from the target on both axes are faded out all along: skipped
  // without a look at their pieces (a margin of one spacing keeps every line that could show).
  const float reach = far_m + spacing;
  for (int i = -n; i <= n; ++i) {
    const float u = static_cast<float>(i) * spacing;
    if (std::abs(u - centre.x()) > reach && std::abs(u - centre.y()) > reach) continue;
    const Rgba c = (i % 5 == 0) ? style::kGridMajor : style::kGridMinor;
    for (int k = 0; k < pieces; ++k) {
      const float v0 = -extent + k * piece, v1 = v0 + piece;
      const Rgba a0 = faded(c, u, v0), a1 = faded(c, u, v1), b0 = faded(c, v0, u), b1 = faded(c, v1, u);
      if (a0[3] > 0 || a1[3] > 0) {
        s.lines.push_back({{u, v0, 0.0f}, a0});
        s.lines.push_back({{u, v1, 0.0f}, a1});
      }
      if (b0[3] > 0 || b1[3] > 0) {
        s.lines.push_back({{v0, u, 0.0f}, b0});
        s.lines.push_back({{v1, u, 0.0f}, b1});
      }
    }
  }
}

void ReplayScene::add_shadows(Scene& s) const {
  // A soft blob under each module: where it is over the ground, and how high (it fades with height).
  for (const Pose& p : poses_) {
    if (!p.drawn) continue;
    const float fade = std::clamp(1.0f - p.p.z() / 12.0f, 0.15f, 1.0f);
    Rgba c = style::kShadow;
    c[3] = static_cast<std::uint8_t>(std::lround(c[3] * fade));
    s.shadows.push_back({{p.p.x(), p.p.y(), 0.001f}, {0, 0, 1}, 0.6f * module_radius_m_, c});
  }
}

void ReplayScene::add_obstacles(Scene& s) const {
  s.boxes.insert(s.boxes.end(), obstacle_boxes_.begin(), obstacle_boxes_.end());
  s.cylinders.insert(s.cylinders.end(), obstacle_cylinders_.begin(), obstacle_cylinders_.end());
  s.ground_shadows.insert(s.ground_shadows.end(), obstacle_shadows_.begin(), obstacle_shadows_.end());
}

void ReplayScene::add_planned_paths(double t_s, Scene& s) const {
  // Strong ahead of the frame's time, where the body is still to go; faint behind, where its
  // trail is. The segment the time falls in is split at the reference's point then.
  for (const Path& path : paths_) {
    Rgba ahead = path.colour, behind = path.colour;
    ahead[3] = style::kPathAheadAlpha;
    behind[3] = style::kPathBehindAlpha;
    for (std::size_t k = 1; k < path.points.size(); ++k) {
      const PathPoint &a = path.points[k - 1], &b = path.points[k];
      if (!a.drawn || !b.drawn) continue;
      if (b.t_s <= t_s || a.t_s >= t_s) {
        const Rgba& c = b.t_s <= t_s ? behind : ahead;
        s.lines.push_back({a.p, c});
        s.lines.push_back({b.p, c});
        continue;
      }
      const auto u = static_cast<float>((t_s - a.t_s) / (b.t_s - a.t_s));
      const Eigen::Vector3f now = a.p + u * (b.p - a.p);
      s.lines.insert(s.lines.end(), {{a.p, behind}, {now, behind}, {now, ahead}, {b.p, ahead}});
    }
  }
}

void ReplayScene::add_modules(std::size_t frame, const engine::ReplayFrameView& f, Scene& s) const {
  const std::span<const float> forces_N =
      options_.member_forces ? replay_.member_forces(frame) : std::span<const float>();
  constexpr auto kMembers = static_cast<std::size_t>(engine::kMembersPerModule);
  for (int m = 0; m < modules_; ++m) {
    const Pose& p = poses_[static_cast<std::size_t>(m)];
    if (!p.drawn) continue;
    // By force only where the frame has every member's (a free module's are NaN): a module is
    // never drawn half in forces, half in its body's colour.
    const std::span<const float> own =
        forces_N.empty() ? forces_N : forces_N.subspan(kMembers * static_cast<std::size_t>(m), kMembers);
    const bool by_force = !own.empty() && std::all_of(own.begin(), own.end(), [](float x) { return std::isfinite(x); });
    const Rgba c = style::body_colour(f.module_body[m]);
    for (std::size_t k = 0; k < kMembers; ++k) {
      const auto& [a, b] = members_M_[k];
      const Rgba colour = by_force ? force_colour(own[k], force_scale_N_) : c;
      // Twice as thick in forces: the layer is about the members, and the thin tubes' colours
      // are hard to tell apart at a whole assembly's distance.
      s.tubes.push_back({p.p + p.R * a, p.p + p.R * b, by_force ? 2.0f * member_radius_m_ : member_radius_m_, colour});
    }
  }
}

void ReplayScene::add_rotors(const engine::ReplayFrameView& f, Scene& s) const {
  const auto& h = replay_.header();
  const float r = static_cast<float>(h.rotor_radius_m);
  for (int m = 0; m < modules_; ++m) {
    const Pose& p = poses_[static_cast<std::size_t>(m)];
    if (!p.drawn) continue;
    for (int k = 0; k < 4; ++k) {
      const int i = 4 * m + k;
      const Eigen::Vector3f centre = p.p + p.R * hubs_M_[k];
      const Eigen::Vector3f axis = p.R * axes_M_[k];
      const std::uint8_t flags = f.rotor_flags[i];
      if (flags & (engine::kRotorFailed | engine::kRotorStuck | engine::kRotorDegraded)) {
        // A faulty rotor: off a red disk with a cross, stuck a magenta and degraded a brown disk
        // with a bar, lying just above the disk in its plane; the mark yellow while the
        // controller does not know of the fault.
        const bool off = (flags & engine::kRotorFailed) != 0;
        const Rgba disk = off ? style::kFailedRotor : (flags & engine::kRotorStuck) ? style::kStuckRotor : style::kDegradedRotor;
        const Rgba mark = (flags & engine::kRotorUndetected) ? style::kUndetectedMark : style::kFailedCross;
        s.disks.push_back({centre, axis, r, disk, false});
        const Eigen::Vector3f u = p.R * Eigen::Vector3f(0.7071f, 0.7071f, 0.0f), v = p.R * Eigen::Vector3f(-0.7071f, 0.7071f, 0.0f);
        const Eigen::Vector3f lift = 0.004f * axis;
        const float w = std::max(0.12f * r, 0.8f * rig_.pixel_m());
        s.tubes.push_back({centre + lift - 0.9f * r * u, centre + lift + 0.9f * r * u, w, mark});
        if (off) s.tubes.push_back({centre + lift - 0.9f * r * v, centre + lift + 0.9f * r * v, w, mark});
        continue;
      }
      // An unknown speed is flat grey like the failure's flat red: a signal, not a shade of the ramp.
      const bool known = style::rotor_speed_known(f.rotor_speed_rad_s[i], h.rotor_speed_max_rad_s);
      s.disks.push_back({centre, axis, r, style::rotor_colour(f.rotor_speed_rad_s[i], h.rotor_speed_max_rad_s), known});
    }
  }
}

std::vector<std::pair<int, int>> ReplayScene::captures_at(double t_s) const {
  std::vector<std::pair<int, int>> active;
  for (const engine::ReplayEvent& e : replay_.events()) {
    if (e.t_s > t_s) break;
    if (!e.data.contains("bodies") || !e.data["bodies"].is_array() || e.data["bodies"].size() != 2) continue;
    const auto& b = e.data["bodies"];
    if (!b[0].is_number_integer() || !b[1].is_number_integer()) continue;
    const std::pair<int, int> pair{b[0].get<int>(), b[1].get<int>()};
    if (e.type == "capture") active.push_back(pair);
    if (e.type == "latch" || e.type == "release" || e.type == "merge") std::erase(active, pair);
  }
  return active;
}

void ReplayScene::ports_of(const engine::ReplayFrameView& f, const std::vector<Pose>& poses,
                           std::vector<Eigen::Vector3f>& corner, std::vector<PortState>& state) const {
  const std::size_t n = 4 * static_cast<std::size_t>(modules_);
  corner.resize(n);
  for (std::size_t i = 0; i < n; ++i) corner[i] = poses[i / 4].p + poses[i / 4].R * corners_M_[i % 4];
  const auto captures = captures_at(f.t_s);
  // Sweep along x: only corners within the capture distance in x can be neighbours. Only drawn
  // modules' corners take part (all finite, so the sort's order is strict); the rest stay open.
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (poses[i / 4].drawn) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return corner[a].x() < corner[b].x() || (corner[a].x() == corner[b].x() && a < b);
  });
  state.assign(n, PortState::Open);
  const std::size_t sweep = order.size();
  for (std::size_t oi = 0; oi < sweep; ++oi) {
    const std::uint32_t i = order[oi];
    for (std::size_t oj = oi + 1; oj < sweep && corner[order[oj]].x() - corner[i].x() <= kCapturedJoint_m; ++oj) {
      const std::uint32_t j = order[oj];
      if (i / 4 == j / 4) continue;
      const float d = (corner[i] - corner[j]).norm();
      const int bi = f.module_body[i / 4], bj = f.module_body[j / 4];
      if (bi == bj && d <= kLatchedJoint_m) {
        state[i] = state[j] = PortState::Latched;
      } else if (bi != bj && d <= kCapturedJoint_m) {
        const bool captured = std::any_of(captures.begin(), captures.end(), [&](const auto& c) {
          return (c.first == bi && c.second == bj) || (c.first == bj && c.second == bi);
        });
        if (captured) {
          if (state[i] != PortState::Latched) state[i] = PortState::Captured;
          if (state[j] != PortState::Latched) state[j] = PortState::Captured;
        }
      }
    }
  }
}

std::vector<PortState> ReplayScene::port_states(std::size_t frame) const {
  const engine::ReplayFrameView f = replay_.frame(frame);
  std::vector<Pose> poses;
  poses_of(f, poses);
  std::vector<Eigen::Vector3f> corner;
  std::vector<PortState> state;
  ports_of(f, poses, corner, state);
  return state;
}

ReplayScene::BodyCount ReplayScene::body_count(const engine::ReplayFrameView& f) {
  std::vector<std::uint16_t> ids(f.module_body.begin(), f.module_body.end());
  std::sort(ids.begin(), ids.end());
  BodyCount count;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j < ids.size() && ids[j] == ids[i]) ++j;
    count.largest = std::max(count.largest, static_cast<int>(j - i));
    ++count.bodies;
    i = j;
  }
  return count;
}

int ReplayScene::largest_body_modules(std::size_t frame) const { return body_count(replay_.frame(frame)).largest; }

void ReplayScene::add_ports(const engine::ReplayFrameView& f, Scene& s) {
  ports_of(f, poses_, port_corners_, port_states_);
  for (std::size_t i = 0; i < port_states_.size(); ++i) {
    if (!poses_[i / 4].drawn) continue;
    const Rgba c = port_states_[i] == PortState::Latched    ? style::kPortLatched
                   : port_states_[i] == PortState::Captured ? style::kPortCaptured
                                                            : style::kPortOpen;
    s.spheres.push_back({port_corners_[i], port_radius_m_, c});
  }
}

void ReplayScene::add_payloads(Scene& s) const {
  for (const engine::ReplayPayload& pl : replay_.header().payloads) {
    if (pl.module < 0 || pl.module >= modules_ || pl.vertex < 1 || pl.vertex > 4) continue;
    const Pose& p = poses_[static_cast<std::size_t>(pl.module)];
    if (!p.drawn) continue;
    // A ball whose volume goes with the mass: 4 cm across for 100 g, never larger than the
    // module it hangs on (337 kg; a replay may say 1e300 kg).
    const float r = std::min(0.02f * static_cast<float>(std::cbrt(std::max(pl.mass_kg, 0.0) / 0.1)), module_radius_m_);
    s.spheres.push_back({p.p + p.R * corners_M_[static_cast<std::size_t>(pl.vertex - 1)] * 1.0f, std::max(r, 0.01f),
                         style::kPayload});
  }
}

void ReplayScene::add_trails(double t_s, std::size_t frame, Scene& s) {
  // Each module's centroid over the last kTrail_s, at most 40 samples, fading into the past.
  const std::size_t first = replay_.frame_at_time(t_s - style::kTrail_s);
  if (frame <= first) return;
  const std::size_t stride = std::max<std::size_t>(1, (frame - first) / 40);
  std::vector<Eigen::Vector3f>& before = trail_from_;  // each module's previous sample
  std::vector<char>& had = trail_drawn_;                 // whether that sample is drawn
  before.resize(static_cast<std::size_t>(modules_));
  had.resize(static_cast<std::size_t>(modules_));
  const engine::ReplayFrameView start = replay_.frame(first);
  for (int m = 0; m < modules_; ++m) {
    const auto mu = static_cast<std::size_t>(m);
    had[mu] = module_drawn(start, m);
    before[mu] = had[mu] ? module_position(start, m) : Eigen::Vector3f::Zero();
  }
  for (std::size_t i = first + stride;; i = std::min(frame, i + stride)) {
    const engine::ReplayFrameView f = replay_.frame(i);
    const float age = static_cast<float>((t_s - replay_.frame_time_s(i)) / style::kTrail_s);
    for (int m = 0; m < modules_; ++m) {
      const auto mu = static_cast<std::size_t>(m);
      // A segment only between two drawn samples: a trail breaks where the pose is not known.
      const bool drawn = module_drawn(f, m);
      const Eigen::Vector3f p = drawn ? module_position(f, m) : Eigen::Vector3f::Zero();
      if (drawn && had[mu]) {
        Rgba c = style::body_colour(f.module_body[m]);
        c[3] = static_cast<std::uint8_t>(std::lround(200.0f * std::clamp(1.0f - age, 0.0f, 1.0f)));
        s.lines.push_back({before[mu], c});
        s.lines.push_back({p, c});
      }
      before[mu] = p;
      had[mu] = drawn;
    }
    if (i == frame) break;
  }
}

void ReplayScene::add_flashes(double t_s, Scene& s) const {
  for (const Event& e : events_) {
    const double age = t_s - e.t_s;
    if (age < 0.0 || age > style::kFlashDuration_s) continue;
    const float u = static_cast<float>(age / style::kFlashDuration_s);
    Rgba c = flash_colour(e.type);
    c[3] = static_cast<std::uint8_t>(std::lround(c[3] * (1.0f - u)));
    s.glows.push_back({e.centre, e.radius_m * (0.3f + 0.5f * u), c});
  }
}

void ReplayScene::add_overlay(std::size_t frame, const engine::ReplayFrameView& f, Scene& s) const {
  const int size = std::max(11, height_px_ / 45);
  int failed = 0, stuck = 0, degraded = 0;
  for (std::uint8_t flag : f.rotor_flags) {
    failed += (flag & engine::kRotorFailed) ? 1 : 0;
    stuck += (flag & engine::kRotorStuck) ? 1 : 0;
    degraded += (flag & engine::kRotorDegraded) ? 1 : 0;
  }
  const auto [largest, bodies] = body_count(f);
  int level = 0;
  while ((1 << (2 * (level + 1))) <= largest) ++level;
  const bool at_end = frame + 1 == replay_.frame_count();
  // Names from the file as one printable line, cut to what an overlay line can hold.
  const auto shown = [](const std::string& text, std::size_t most) {
    std::string p = engine::printable(text);
    if (p.size() > most) p = p.substr(0, most - 3) + "...";
    return p;
  };
  const std::string status = at_end ? shown(replay_.status(), 40) : "flying";
  std::vector<std::string> lines = {
      fmt::format("t {} s of {} s", seconds_text(f.t_s), seconds_text(replay_.duration_s())),
      fmt::format("{}: level {} reached, largest body {} of {} modules, {} bod{}", shown(replay_.header().scenario, 60),
                  level, largest, modules_, bodies, bodies == 1 ? "y" : "ies"),
      stuck + degraded == 0 ? fmt::format("rotors failed {} of {}   status {}", failed, 4 * modules_, status)
                            : fmt::format("rotors off {}, stuck {}, degraded {} of {}   status {}", failed, stuck, degraded,
                                          4 * modules_, status),
  };
  // Said only when it happens (a diverged flight's last frames), so other frames are as before.
  std::string unknown;
  if (unknowns_.modules_not_drawn > 0)
    unknown = fmt::format("not drawn: {} of {} modules (pose not finite or beyond {:g} km)", unknowns_.modules_not_drawn,
                          modules_, kDrawableRange_m / 1000.0f);
  if (unknowns_.rotor_speeds > 0)
    unknown += fmt::format("{}rotor speed not finite: {} (grey)", unknown.empty() ? "" : "; ", unknowns_.rotor_speeds);
  if (!unknown.empty()) lines.push_back(unknown);
  const int pad = size / 2;
  std::string text;
  for (const auto& l : lines) text += (text.empty() ? "" : "\n") + l;
  s.labels.push_back({2 * pad, 2 * pad + size, text, style::kOverlayText, size, style::kOverlayPanel, pad});
  // Scale: what a grid square is.
  const float spacing = grid_spacing_m();
  s.labels.push_back({2 * pad, height_px_ - 2 * pad, fmt::format("grid {:g} m, every fifth line {:g} m", spacing, 5 * spacing),
                      style::kOverlayText, size, style::kOverlayPanel, pad});
}

void ReplayScene::add_force_legend(int bottom_px, Scene& s) const {
  // As the truss picture's (truss_scene.h), right-aligned, its panel ending 1.5 lines above bottom_px.
  const int size = std::max(11, height_px_ / 50);
  render::add_force_legend(s, force_scale_N_, width_px_ - 26 * size, bottom_px - 5 * size, size);
}

int ReplayScene::add_legend(Scene& s) const {
  const int size = std::max(11, height_px_ / 50);
  const int line = size * 5 / 4 + 2;
  const int swatch = size;
  struct Entry {
    Rgba colour;
    const char* text;
  };
  std::vector<Entry> entries = {{style::kFailedRotor, "failed rotor (black cross)"},
                                {style::kPortOpen, "port open"},
                                {style::kPortCaptured, "port captured (pulled in)"},
                                {style::kPortLatched, "port latched"},
                                {style::kPayload, "payload"}};
  // Only in replays that have them, so the legend of every other replay is as before.
  if (options_.obstacles && !(obstacle_boxes_.empty() && obstacle_cylinders_.empty())) {
    Rgba swatch = style::kObstacle;
    swatch[3] = 255;
    entries.push_back({swatch, "obstacle (translucent)"});
  }
  if (options_.planned_paths && !paths_.empty()) entries.push_back({paths_.front().colour, "planned path (faint behind)"});
  // Only in frames that show one, so the legend of every other frame is as before.
  if (unknowns_.rotor_speeds > 0) entries.insert(entries.begin() + 1, {style::kUnknownRotor, "rotor speed not finite"});
  // The fault kinds of this replay's faults, after the failed rotor (an older replay has none).
  std::size_t after = 1;
  if (faults_stuck_) entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(after++), {style::kStuckRotor, "stuck rotor (bar)"});
  if (faults_degraded_)
    entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(after++), {style::kDegradedRotor, "degraded rotor (bar)"});
  if (faults_undetected_)
    entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(after++), {style::kUndetectedMark, "fault not detected (yellow mark)"});
  const int rows = 2 + static_cast<int>(entries.size());
  const int width = 30 * size * 3 / 5 + 3 * swatch;
  const int x0 = width_px_ - width - size, y0 = height_px_ - rows * line - 2 * size;
  s.panels.push_back({x0, y0, width, rows * line + size, style::kOverlayPanel});
  // The thrust ramp, 0 to 100 %, as 20 swatches.
  s.labels.push_back({x0 + size / 2, y0 + line, "rotor thrust 0 .. 100 %", style::kOverlayText, size});
  const int bar_w = width - size;
  for (int i = 0; i < 20; ++i) {
    s.panels.push_back({x0 + size / 2 + i * bar_w / 20, y0 + line + size / 2, bar_w / 20 + 1, swatch / 2,
                        style::thrust_colour((i + 0.5) / 20.0)});
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = y0 + (3 + static_cast<int>(i)) * line;
    s.panels.push_back({x0 + size / 2, y - swatch + 2, swatch, swatch - 2, entries[i].colour});
    s.labels.push_back({x0 + size / 2 + swatch + size / 2, y, entries[i].text, style::kOverlayText, size});
  }
  return y0;
}

}  // namespace ftasim::render
