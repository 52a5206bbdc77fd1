// Tests of tools/render/replay_scene: ports, bodies and event flashes read from a real docking replay; obstacles and planned paths from the header; replays of NaN, infinities and huge values.
#include "tools/render/replay_scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "assembly/tetrahedron.h"
#include "tests/tools/cli/run_ftasim.h"
#include "tests/tools/render/test_replay.h"
#include "tools/render/camera_rig.h"
#include "tools/render/style.h"

namespace ftasim::render {
namespace {

// scenarios/dock_pair.yaml, run once for the whole suite: two Tetracopters dock at one port while the
// target's other two modules hover at their stand-offs.
const engine::ReplayReader& dock_pair() {
  static const std::filesystem::path dir = [] {
    const auto d = ftasim::testing::scratch("render_dock_pair");
    const auto r = ftasim::testing::run_ftasim("run scenarios/dock_pair.yaml --out '" + d.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  static const engine::ReplayReader replay((dir / "replay.ftr").string());
  return replay;
}

double event_time(const engine::ReplayReader& r, const std::string& type) {
  for (const auto& e : r.events()) {
    if (e.type == type) return e.t_s;
  }
  ADD_FAILURE() << "no " << type << " event";
  return 0.0;
}

int count(const std::vector<PortState>& s, PortState x) { return static_cast<int>(std::count(s.begin(), s.end(), x)); }

TEST(ReplayScene, PortsGoFromOpenToCapturedToLatched) {
  const engine::ReplayReader& r = dock_pair();
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  const ReplayScene scene(r, rig, {}, 320, 240);
  const double capture = event_time(r, "capture"), latch = event_time(r, "latch");
  ASSERT_LT(capture, latch);

  const auto before = scene.port_states(r.frame_at_time(capture - 0.5));
  EXPECT_EQ(count(before, PortState::Open), 16);
  EXPECT_EQ(scene.largest_body_modules(r.frame_at_time(capture - 0.5)), 1);

  // Half way through the capture: the one port's two vertices are being pulled together.
  const auto during = scene.port_states(r.frame_at_time(0.5 * (capture + latch)));
  EXPECT_EQ(count(during, PortState::Captured), 2);
  EXPECT_EQ(count(during, PortState::Latched), 0);

  // After the merge: one rigid body of two modules, the shared vertex latched, the others open.
  const std::size_t after = r.frame_count() - 1;
  const auto done = scene.port_states(after);
  EXPECT_EQ(count(done, PortState::Latched), 2);
  EXPECT_EQ(count(done, PortState::Captured), 0);
  EXPECT_EQ(count(done, PortState::Open), 14);
  EXPECT_EQ(scene.largest_body_modules(after), 2);
}

TEST(ReplayScene, DockingEventsFlashWhereTheyHappenAndFade) {
  const engine::ReplayReader& r = dock_pair();
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  ReplayScene builder(r, rig, {}, 320, 240);
  const double capture = event_time(r, "capture");
  Scene s;
  builder.build(capture - 0.05, s);
  EXPECT_TRUE(s.glows.empty());
  builder.build(capture + 0.1, s);
  ASSERT_EQ(s.glows.size(), 1u);
  const std::uint8_t early = s.glows[0].colour[3];
  // The flash sits between the two modules (at their mean centroid at the event).
  const auto f = r.frame(r.frame_at_time(capture));
  const Eigen::Vector3f mean = 0.5f * (Eigen::Vector3f(f.module_pose[0], f.module_pose[1], f.module_pose[2]) +
                                       Eigen::Vector3f(f.module_pose[7], f.module_pose[8], f.module_pose[9]));
  EXPECT_LT((s.glows[0].centre - mean).norm(), 1e-4f);
  builder.build(capture + 0.6, s);
  ASSERT_EQ(s.glows.size(), 1u);
  EXPECT_LT(s.glows[0].colour[3], early);  // fading
  // Gone after the flash's duration (the latch's own green flash may have begun by then).
  builder.build(capture + style::kFlashDuration_s + 0.01, s);
  for (const Sphere& g : s.glows) EXPECT_NE(g.colour[0], style::kFlashCapture[0]);
  builder.build(event_time(r, "latch") + 0.1, s);
  ASSERT_EQ(s.glows.size(), 1u);
  EXPECT_EQ(s.glows[0].colour[1], style::kFlashLatch[1]);
}

TEST(ReplayScene, MembersTakeTheirBodysColourAndTheOverlaySaysWhatHappened) {
  const engine::ReplayReader& r = dock_pair();
  const CameraRig rig(r, CameraMode::Follow, 0.0, r.duration_s(), 640, 360);
  ReplayScene builder(r, rig, {}, 640, 360);
  Scene s;
  builder.build(0.0, s);
  ASSERT_EQ(s.tubes.size(), 96u);
  EXPECT_NE(s.tubes[0].colour, s.tubes[24].colour);  // modules 0 and 1: two bodies, two colours
  builder.build(r.duration_s(), s);
  EXPECT_EQ(s.tubes[0].colour, s.tubes[24].colour);  // one body after the merge
  ASSERT_FALSE(s.labels.empty());
  EXPECT_NE(s.labels[0].text.find("level 0 reached, largest body 2 of 4 modules, 3 bodies"), std::string::npos)
      << s.labels[0].text;
  EXPECT_NE(s.labels[0].text.find("status ok"), std::string::npos) << s.labels[0].text;
}

TEST(ReplayScene, EveryModulePartIsInItsBatch) {
  // One module with a payload at its top vertex: 24 members, 4 rotors, 4 ports and the payload.
  auto header = testing::test_header(1);
  header.payloads.push_back({"camera", 0.2, 0, 4});
  const std::string path = testing::write_replay("parts", header, testing::level_modules({{0, 0, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  ReplayScene builder(r, rig, {}, 320, 240);
  Scene s;
  builder.build(r.duration_s(), s);
  EXPECT_EQ(s.tubes.size(), 24u);
  EXPECT_EQ(s.disks.size(), 4u);
  ASSERT_EQ(s.spheres.size(), 5u);
  // The payload sits at vertex 4 (the top): circumradius above the centroid.
  const float R = static_cast<float>(assembly::circumradius_m(header.module_edge_m));
  EXPECT_NEAR(s.spheres.back().centre.z(), 1.0f + R, 1e-5f);
  // Every member ends inside the module's circumsphere.
  for (const Tube& t : s.tubes) {
    EXPECT_LE((t.a - Eigen::Vector3f(0, 0, 1)).norm(), R + 1e-5f);
    EXPECT_LE((t.b - Eigen::Vector3f(0, 0, 1)).norm(), R + 1e-5f);
  }
  std::filesystem::remove(path);
}


// Every number of a scene finite: what the renderer receives can hold no NaN or infinity,
// whatever the replay held.
std::string first_non_finite(const Scene& s) {
  const auto bad = [](const Eigen::Vector3f& v) { return !v.allFinite(); };
  if (bad(s.camera.eye) || bad(s.camera.target) || bad(s.camera.up) || !std::isfinite(s.camera.near_m) ||
      !std::isfinite(s.camera.far_m) || !(s.camera.near_m > 0.0f) || !(s.camera.far_m > s.camera.near_m))
    return "camera";
  if (!std::isfinite(s.ground_half_extent_m)) return "ground";
  for (const Tube& t : s.tubes)
    if (bad(t.a) || bad(t.b) || !std::isfinite(t.radius_m)) return "tube";
  for (const auto* disks : {&s.disks, &s.shadows})
    for (const Disk& d : *disks)
      if (bad(d.centre) || bad(d.normal) || !std::isfinite(d.radius_m)) return "disk";
  for (const auto* balls : {&s.spheres, &s.glows})
    for (const Sphere& b : *balls)
      if (bad(b.centre) || !std::isfinite(b.radius_m)) return "sphere";
  for (const LineVertex& l : s.lines)
    if (bad(l.p)) return "line";
  for (const LineVertex& l : s.ground_shadows)
    if (bad(l.p)) return "ground shadow";
  for (const Box& b : s.boxes)
    if (bad(b.centre) || bad(b.half_size_m) || !std::isfinite(b.yaw_rad)) return "box";
  for (const Cylinder& c : s.cylinders)
    if (bad(c.a) || bad(c.b) || !std::isfinite(c.radius_m)) return "cylinder";
  return "";
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
using testing::bad_values_replay;

TEST(ReplayScene, NonFiniteAndFarPosesAreLeftOutOfEveryLayer) {
  const std::string path = bad_values_replay();
  const engine::ReplayReader r(path);
  const double t_end = r.duration_s();
  for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Orbit, CameraMode::Follow, CameraMode::Top}) {
    for (const auto& [from, to] : {std::pair{0.0, t_end}, std::pair{t_end, t_end}, std::pair{0.5, 0.7}}) {
      const CameraRig rig(r, mode, from, to, 320, 240);
      SceneOptions options;
      options.legend = true;
      ReplayScene builder(r, rig, options, 320, 240);
      Scene s;
      for (const double t : {from, 0.5 * (from + to), to}) {
        builder.build(t, s);
        EXPECT_EQ(first_non_finite(s), "") << "camera " << static_cast<int>(mode) << " t " << t;
      }
      // The last frame: modules 0 and 5 drawn, whole; nothing of the other six.
      builder.build(t_end, s);
      EXPECT_EQ(s.tubes.size(), 2u * 24u);
      EXPECT_EQ(s.disks.size(), 2u * 4u);
      EXPECT_EQ(s.shadows.size(), 2u);
      ASSERT_EQ(s.spheres.size(), 2u * 4u + 1u);  // ports, and the payload of module 5 (not that of module 1)
      EXPECT_LE(s.spheres.back().radius_m, static_cast<float>(assembly::circumradius_m(r.header().module_edge_m)));
      // Module 0's rotors: three unknown (flat grey), the 1e38 one at full thrust.
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(s.disks[static_cast<std::size_t>(k)].colour, style::kUnknownRotor) << k;
        EXPECT_FALSE(s.disks[static_cast<std::size_t>(k)].lit) << k;
      }
      EXPECT_EQ(s.disks[3].colour, style::thrust_colour(1.0));
      // The flash of the capture is at module 0 alone (module 1 is lost); the fault on module 1 has none.
      builder.build(0.02 * 32 + 0.1, s);
      ASSERT_EQ(s.glows.size(), 1u);
      EXPECT_LT((s.glows[0].centre - Eigen::Vector3f(0, 0, 1)).norm(), 1e-5f);
      // The overlay says what is missing, the legend what the grey means.
      builder.build(t_end, s);
      ASSERT_FALSE(s.labels.empty());
      EXPECT_NE(s.labels[0].text.find("not drawn: 6 of 8 modules"), std::string::npos) << s.labels[0].text;
      EXPECT_NE(s.labels[0].text.find("rotor speed not finite: 3"), std::string::npos) << s.labels[0].text;
      EXPECT_NE(s.labels[0].text.find("status diverged"), std::string::npos) << s.labels[0].text;
      EXPECT_TRUE(std::any_of(s.labels.begin(), s.labels.end(),
                              [](const Label& l) { return l.text == "rotor speed not finite"; }));
      // The calm frames say nothing of it.
      builder.build(0.2, s);
      EXPECT_EQ(s.labels[0].text.find("not drawn"), std::string::npos) << s.labels[0].text;
      EXPECT_FALSE(std::any_of(s.labels.begin(), s.labels.end(),
                               [](const Label& l) { return l.text == "rotor speed not finite"; }));
      EXPECT_EQ(s.tubes.size(), 8u * 24u);
      // Ports of lost modules are open and not drawn; the rest as always.
      const auto ports = builder.port_states(r.frame_count() - 1);
      EXPECT_EQ(ports.size(), 32u);
      EXPECT_EQ(count(ports, PortState::Open), 32);
    }
  }
  std::filesystem::remove(path);
}

TEST(ReplayScene, TheCameraFramesOnlyTheModulesItDraws) {
  const std::string path = bad_values_replay();
  const engine::ReplayReader r(path);
  // Over the bad frames alone: modules 0 and 5 are all there is, at x = 0 and x = 3.
  const CameraRig rig(r, CameraMode::Fixed, 0.62, r.duration_s(), 320, 240);
  const Camera c = rig.at(r.duration_s());
  EXPECT_NEAR(c.target.x(), 1.5f, 1e-4f);
  EXPECT_NEAR(c.target.y(), 0.0f, 1e-4f);
  EXPECT_LT((c.eye - c.target).norm(), 20.0f);  // framed for a few metres, not for 1e38 m
  std::filesystem::remove(path);
}

TEST(ReplayScene, TheCameraFramesTheObstaclesButFollowsTheModules) {
  auto header = testing::test_header(1);
  engine::ReplayObstacle wall;
  wall.centre_m = {10.0, 0.0, 1.0};
  wall.size_m = {0.2, 4.0, 2.0};
  engine::ReplayObstacle lost = wall;
  lost.centre_m[0] = -1e6;  // not drawn, not framed
  header.obstacles = {wall, lost};
  const std::string path = testing::write_replay("framed", header, testing::level_modules({{0, 0, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const float R = static_cast<float>(assembly::circumradius_m(header.module_edge_m));
  // From the module's room (x from -R) to the wall's far face (x 10.1): centred between.
  for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Orbit, CameraMode::Top}) {
    const Camera c = CameraRig(r, mode, 0.0, r.duration_s(), 320, 240).at(0.0);
    EXPECT_NEAR(c.target.x(), 0.5f * (10.1f - R), 1e-4f) << static_cast<int>(mode);
    EXPECT_LT((c.eye - c.target).norm(), 40.0f) << static_cast<int>(mode);
  }
  const Camera follow = CameraRig(r, CameraMode::Follow, 0.0, r.duration_s(), 320, 240).at(0.0);
  EXPECT_LT((follow.target - Eigen::Vector3f(0, 0, 1)).norm(), 1e-5f);
  std::filesystem::remove(path);
}

TEST(ReplayScene, AReplayWithNothingToDrawStillHasSkyAndGround) {
  auto header = testing::test_header(2);
  testing::TestFrame f = testing::level_modules({{0, 0, 1}, {1, 0, 1}}, kNaN);
  f.pose[0] = kNaN;
  f.pose[7 + 2] = kInf;
  const std::string path = testing::write_replay("all_lost", header, f, 5);
  const engine::ReplayReader r(path);
  for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Orbit, CameraMode::Follow, CameraMode::Top}) {
    const CameraRig rig(r, mode, 0.0, r.duration_s(), 320, 240);
    ReplayScene builder(r, rig, {}, 320, 240);
    Scene s;
    builder.build(r.duration_s(), s);
    EXPECT_EQ(first_non_finite(s), "");
    EXPECT_TRUE(s.tubes.empty() && s.disks.empty() && s.spheres.empty() && s.shadows.empty());
    EXPECT_GE(s.ground_half_extent_m, 10.0f);
    EXPECT_FALSE(s.lines.empty());  // the grid
    EXPECT_LT((s.camera.target - Eigen::Vector3f(0, 0, 1)).norm(), 1e-5f);
    ASSERT_FALSE(s.labels.empty());
    EXPECT_NE(s.labels[0].text.find("not drawn: 2 of 2 modules"), std::string::npos) << s.labels[0].text;
  }
  std::filesystem::remove(path);
}

TEST(ReplayScene, AFlightKilometresAcrossHasAGridOfAFewHundredLines) {
  // Two modules 280 km apart (each within the drawable range): a 1 m or 10 m grid would be
  // tens of millions of line pieces; the spacing grows by powers of ten instead.
  auto header = testing::test_header(2);
  const std::string path =
      testing::write_replay("far_apart", header, testing::level_modules({{-9.9e4, -9.9e4, 1}, {9.9e4, 9.9e4, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  ReplayScene builder(r, rig, {}, 320, 240);
  Scene s;
  builder.build(r.duration_s(), s);
  EXPECT_EQ(first_non_finite(s), "");
  EXPECT_LT(s.lines.size(), 100000u);
  EXPECT_GT(s.lines.size(), 100u);
  EXPECT_EQ(s.tubes.size(), 48u);
  ASSERT_GE(s.labels.size(), 2u);
  EXPECT_NE(s.labels[1].text.find("grid 10000 m"), std::string::npos) << s.labels[1].text;
  std::filesystem::remove(path);
}

TEST(ReplayScene, FrameTimesOfAnySizeFitTheOverlay) {
  const auto header = testing::test_header(1);
  const testing::TestFrame f = testing::level_modules({{0, 0, 1}}, 1400.0);
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("ftasim_render_long_times_" + std::to_string(::getpid()) + ".ftr");
  {
    engine::ReplayWriter w(p.string(), header);
    w.write_frame(0.0, f.pose, f.body, f.rotor_speed_rad_s, f.flags);
    w.write_frame(1e300, f.pose, f.body, f.rotor_speed_rad_s, f.flags);
    w.finish("ok");
  }
  const engine::ReplayReader r(p.string());
  for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Orbit, CameraMode::Follow}) {
    const CameraRig rig(r, mode, 0.0, 1e300, 320, 240);
    ReplayScene builder(r, rig, {}, 320, 240);
    Scene s;
    builder.build(1e300, s);
    EXPECT_EQ(first_non_finite(s), "");
    ASSERT_FALSE(s.labels.empty());
    EXPECT_EQ(s.labels[0].text.rfind("t 1e+300 s of 1e+300 s\n", 0), 0u) << s.labels[0].text;
    builder.build(0.0, s);
    EXPECT_EQ(s.labels[0].text.rfind("t 0.00 s of 1e+300 s\n", 0), 0u) << s.labels[0].text;
  }
  std::filesystem::remove(p);
}

TEST(ReplayScene, AHeaderThatCannotBeFramedIsRefusedNotDrawn) {
  auto header = testing::test_header(1);
  header.module_edge_m = 1e300;  // finite: a replay file may hold it
  const std::string path = testing::write_replay("huge_module", header, testing::level_modules({{0, 0, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  EXPECT_THROW(CameraRig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240), std::invalid_argument);
  std::filesystem::remove(path);
}

// A header with a box turned by 90 degrees, a pillar, one obstacle out of the drawable range and
// one buried under the ground, and the planned paths of body 1 (along +x, 0.1 m every 0.1 s)
// and body 3 (whose middle point is out of range).
engine::ReplayHeader field_header() {
  auto h = testing::test_header(4);
  engine::ReplayObstacle box;
  box.centre_m = {2.0, 1.0, 0.5};
  box.size_m = {0.8, 0.6, 1.0};
  box.yaw_deg = 450.0;  // one turn and a quarter
  engine::ReplayObstacle pillar;
  pillar.shape = engine::ReplayObstacleShape::Cylinder;
  pillar.centre_m = {-2.0, 0.0, 1.0};
  pillar.radius_m = 0.3;
  pillar.height_m = 2.0;
  engine::ReplayObstacle far = box;
  far.centre_m[1] = 1e6;
  engine::ReplayObstacle buried = pillar;
  buried.centre_m[2] = -5.0;
  h.obstacles = {box, pillar, far, buried};
  engine::ReplayPlannedPath along{1, {}, {}};
  for (int k = 0; k <= 4; ++k) {
    along.t_s.push_back(k / 10.0);
    along.points_m.push_back({0.1 * k, 0.0, 1.0});
  }
  h.planned_paths = {along, {3, {0.0, 0.1, 0.2, 0.3}, {{{0, 1, 1}}, {{0, 1e6, 1}}, {{0, 1.2, 1}}, {{0, 1.3, 1}}}}};
  return h;
}

TEST(ReplayScene, ObstaclesComeFromTheHeaderWithTheirShadows) {
  const std::string path = testing::write_replay(
      "obstacles", field_header(), testing::level_modules({{0, 0, 1}, {0.6, 0, 1}, {0, 0.6, 1}, {0.6, 0.6, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  SceneOptions options;
  options.legend = true;
  ReplayScene builder(r, rig, options, 320, 240);
  Scene s;
  builder.build(r.duration_s(), s);
  EXPECT_EQ(first_non_finite(s), "");
  // The box and the two cylinders (the buried one is hidden by the ground, not left out); not the far one.
  ASSERT_EQ(s.boxes.size(), 1u);
  ASSERT_EQ(s.cylinders.size(), 2u);
  const Box& box = s.boxes[0];
  EXPECT_EQ(box.centre, Eigen::Vector3f(2.0f, 1.0f, 0.5f));
  EXPECT_EQ(box.half_size_m, Eigen::Vector3f(0.4f, 0.3f, 0.5f));
  EXPECT_NEAR(box.yaw_rad, 3.14159265f / 2, 1e-6f);
  EXPECT_EQ(box.colour, style::kObstacle);
  EXPECT_LT(style::kObstacle[3], 255);  // translucent
  EXPECT_EQ(s.cylinders[0].a, Eigen::Vector3f(-2.0f, 0.0f, 0.0f));
  EXPECT_EQ(s.cylinders[0].b, Eigen::Vector3f(-2.0f, 0.0f, 2.0f));
  EXPECT_EQ(s.cylinders[0].radius_m, 0.3f);
  // Shadows of the box and the pillar (none for the buried one): per outline edge a core triangle
  // and two of the soft band, on the ground.
  ASSERT_EQ(s.ground_shadows.size(), 9u * (4u + kCylinderSides));
  for (const LineVertex& v : s.ground_shadows) EXPECT_NEAR(v.p.z(), 0.001f, 1e-6f);
  // The box's core covers its footprint (turned: 0.6 m along x, 0.8 m along y) and the band
  // fades to nothing 0.15 m beyond it (half its smaller half extent).
  float core_x = 0, core_y = 0, band_x = 0, band_y = 0;
  for (std::size_t i = 0; i < 36; ++i) {
    const LineVertex& v = s.ground_shadows[i];
    const Eigen::Vector2f d = (v.p.head<2>() - Eigen::Vector2f(2.0f, 1.0f)).cwiseAbs();
    EXPECT_EQ(v.colour[0] + v.colour[1] + v.colour[2], 0);
    if (v.colour[3] == style::kObstacleShadow[3]) {
      core_x = std::max(core_x, d.x());
      core_y = std::max(core_y, d.y());
    } else {
      EXPECT_EQ(v.colour[3], 0);
      band_x = std::max(band_x, d.x());
      band_y = std::max(band_y, d.y());
    }
  }
  EXPECT_NEAR(core_x, 0.3f, 1e-5f);
  EXPECT_NEAR(core_y, 0.4f, 1e-5f);
  EXPECT_NEAR(band_x, 0.45f, 1e-5f);
  EXPECT_NEAR(band_y, 0.55f, 1e-5f);
  // The legend names them; without the layer, none of it.
  EXPECT_TRUE(std::any_of(s.labels.begin(), s.labels.end(), [](const Label& l) { return l.text == "obstacle (translucent)"; }));
  options.obstacles = false;
  ReplayScene without(r, rig, options, 320, 240);
  without.build(r.duration_s(), s);
  EXPECT_TRUE(s.boxes.empty() && s.cylinders.empty() && s.ground_shadows.empty());
  EXPECT_FALSE(std::any_of(s.labels.begin(), s.labels.end(), [](const Label& l) { return l.text == "obstacle (translucent)"; }));
  std::filesystem::remove(path);

  // Sizes float32 cannot tell from zero, and the largest drawn: every number of the scene finite.
  auto odd = testing::test_header(1);
  engine::ReplayObstacle speck, slab, wire;
  speck.size_m = {1e-300, 1e-300, 1e-300};
  slab.size_m = {1e5, 1e5, 1e-40};
  slab.yaw_deg = -1e300;
  wire.shape = engine::ReplayObstacleShape::Cylinder;
  wire.radius_m = 1e-300;
  wire.height_m = 1e5;
  odd.obstacles = {speck, slab, wire};
  const std::string odd_path = testing::write_replay("odd_obstacles", odd, testing::level_modules({{0, 0, 1}}, 1400.0));
  const engine::ReplayReader odd_replay(odd_path);
  for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Top}) {
    const CameraRig odd_rig(odd_replay, mode, 0.0, odd_replay.duration_s(), 320, 240);
    ReplayScene odd_builder(odd_replay, odd_rig, {}, 320, 240);
    odd_builder.build(odd_replay.duration_s(), s);
    EXPECT_EQ(first_non_finite(s), "");
    EXPECT_EQ(s.boxes.size(), 2u);
    EXPECT_EQ(s.cylinders.size(), 1u);
  }
  std::filesystem::remove(odd_path);
}

TEST(ReplayScene, PlannedPathsAreStrongAheadOfTheFrameAndFaintBehind) {
  const std::string path = testing::write_replay(
      "paths", field_header(), testing::level_modules({{0, 0, 1}, {0.6, 0, 1}, {0, 0.6, 1}, {0.6, 0.6, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  SceneOptions options;
  options.flashes = false;
  ReplayScene with(r, rig, options, 320, 240);
  options.planned_paths = false;
  ReplayScene without(r, rig, options, 320, 240);
  Scene a, b;
  with.build(0.25, a);
  without.build(0.25, b);
  // The paths' lines come after the grid's and the trails': body 1's four segments, the one at
  // 0.25 s split in two; body 3's one segment between two drawn points, split too.
  ASSERT_EQ(a.lines.size(), b.lines.size() + 2u * (5u + 2u));
  const std::vector<LineVertex> lines(a.lines.begin() + static_cast<std::ptrdiff_t>(b.lines.size()), a.lines.end());
  Rgba behind = style::body_colour(1), ahead = style::body_colour(1);
  behind[3] = style::kPathBehindAlpha;
  ahead[3] = style::kPathAheadAlpha;
  const std::vector<std::pair<float, Rgba>> want = {{0.0f, behind}, {0.1f, behind},  {0.1f, behind},  {0.2f, behind},
                                                    {0.2f, behind}, {0.25f, behind}, {0.25f, ahead},  {0.3f, ahead},
                                                    {0.3f, ahead},  {0.4f, ahead}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(lines[i].p.x(), want[i].first, 1e-6f) << i;
    EXPECT_EQ(lines[i].p.y(), 0.0f) << i;
    EXPECT_EQ(lines[i].colour, want[i].second) << i;
  }
  // Body 3: only from 1.2 m to 1.3 m (the point at 1e6 m has no segment), split at 0.25 s.
  EXPECT_EQ(lines[10].p, Eigen::Vector3f(0, 1.2f, 1));
  EXPECT_NEAR(lines[11].p.y(), 1.25f, 1e-6f);
  EXPECT_EQ(lines[11].colour[3], style::kPathBehindAlpha);
  EXPECT_EQ(lines[12].colour[3], style::kPathAheadAlpha);
  EXPECT_EQ(lines[13].p, Eigen::Vector3f(0, 1.3f, 1));
  EXPECT_EQ(lines[10].colour, [] {
    Rgba c = style::body_colour(3);
    c[3] = style::kPathBehindAlpha;
    return c;
  }());
  EXPECT_EQ(first_non_finite(a), "");
  // At the start all of it is ahead; past its end all behind.
  with.build(0.0, a);
  without.build(0.0, b);
  for (std::size_t i = b.lines.size(); i < a.lines.size(); ++i) EXPECT_EQ(a.lines[i].colour[3], style::kPathAheadAlpha);
  with.build(r.duration_s() + 1.0, a);
  without.build(r.duration_s() + 1.0, b);
  for (std::size_t i = b.lines.size(); i < a.lines.size(); ++i) EXPECT_EQ(a.lines[i].colour[3], style::kPathBehindAlpha);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ftasim::render
