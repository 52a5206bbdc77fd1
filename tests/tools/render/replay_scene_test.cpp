// Tests of tools/render/replay_scene: ports, bodies and event flashes read from a real docking replay.
#include "tools/render/replay_scene.h"

#include <algorithm>
#include <filesystem>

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

}  // namespace
}  // namespace ftasim::render
