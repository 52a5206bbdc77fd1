// Tests of tools/render/replay_scene's forces layer: members coloured by the replay's member forces on one scale for the whole replay, free modules as before, the legend, and drawn pixels red in tension and blue in compression where those members are.
#include "tools/render/replay_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "assembly/tetrahedron.h"
#include "tests/tools/render/test_replay.h"
#include "tools/render/camera_rig.h"
#include "tools/render/egl_context.h"
#include "tools/render/force_ramp.h"
#include "tools/render/png_file.h"
#include "tools/render/renderer.h"
#include "tools/render/style.h"

namespace ftasim::render {
namespace {

constexpr std::size_t kMembers = engine::kMembersPerModule;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool has_label(const Scene& s, const std::string& text) {
  return std::any_of(s.labels.begin(), s.labels.end(), [&](const Label& l) { return l.text == text; });
}

// Module 0 in frame i carries (k - 11.5) (i + 1) N in member k (the largest, 11.5 x 3 = 34.5 N,
// in the last of three frames); module 1 is free (NaN) in frame 0 and holds one NaN in frame 1.
std::vector<float> two_module_forces(int i) {
  std::vector<float> f(2 * kMembers, 0.0f);
  for (std::size_t k = 0; k < kMembers; ++k) f[k] = static_cast<float>((static_cast<double>(k) - 11.5) * (i + 1));
  for (std::size_t k = 0; k < kMembers; ++k) f[kMembers + k] = i == 0 ? kNaN : 2.0f;
  if (i == 1) f[kMembers + 5] = kNaN;
  return f;
}

TEST(ReplaySceneForces, MembersTakeTheirForcesColourOnOneScaleForTheWholeReplay) {
  const std::string path = testing::write_replay_with_forces(
      "forces_colours", testing::test_header(2), testing::level_modules({{0, 0, 1}, {1, 0, 1}}, 1400.0), two_module_forces);
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  SceneOptions options;
  options.member_forces = true;
  ReplayScene builder(r, rig, options, 320, 240);
  EXPECT_EQ(builder.force_scale_N(), 34.5);  // the largest |force| of all three frames
  Scene s;
  for (int i = 0; i < 3; ++i) {
    builder.build(0.02 * i, s);
    ASSERT_EQ(s.tubes.size(), 2 * kMembers);
    const auto forces = two_module_forces(i);
    for (std::size_t k = 0; k < kMembers; ++k)
      EXPECT_EQ(s.tubes[k].colour, force_colour(forces[k], 34.5)) << "frame " << i << " member " << k;
    // Module 1 by force only where all its 24 are finite (frame 2); else in its body's colour, whole.
    for (std::size_t k = 0; k < kMembers; ++k)
      EXPECT_EQ(s.tubes[kMembers + k].colour, i == 2 ? force_colour(2.0, 34.5) : style::body_colour(1)) << i << " " << k;
    // The ramp's key, in newtons, even without --legend.
    EXPECT_TRUE(has_label(s, "axial force [N]"));
    EXPECT_TRUE(has_label(s, "tension +34.5"));
    EXPECT_TRUE(has_label(s, "-34.5 compression"));
  }
  // Frame 0's members in the whole replay's scale: -11.5 N is a third of the way to full blue.
  builder.build(0.0, s);
  EXPECT_NE(s.tubes[0].colour, force_colour(-11.5, 11.5));
  // A scale given: its ends, whatever the forces.
  options.force_scale_N = 10.0;
  ReplayScene fixed(r, rig, options, 320, 240);
  EXPECT_EQ(fixed.force_scale_N(), 10.0);
  fixed.build(0.04, s);
  EXPECT_EQ(s.tubes[0].colour, force_colour(-10.0, 10.0));  // -34.5 N: beyond the scale, full blue
  EXPECT_TRUE(has_label(s, "tension +10"));
  // With the colour key too: the force key stacks above it, both on screen.
  options.legend = true;
  ReplayScene both(r, rig, options, 320, 240);
  both.build(0.04, s);
  EXPECT_TRUE(has_label(s, "axial force [N]") && has_label(s, "port latched"));
  for (const Label& l : s.labels) {
    EXPECT_GE(l.y_px, 0) << l.text;
    EXPECT_LE(l.y_px, 240) << l.text;
  }
  const auto title = std::find_if(s.labels.begin(), s.labels.end(), [](const Label& l) { return l.text == "axial force [N]"; });
  const auto key = std::find_if(s.labels.begin(), s.labels.end(), [](const Label& l) { return l.text == "rotor thrust 0 .. 100 %"; });
  EXPECT_LT(title->y_px, key->y_px);
  // Without the layer: the bodies' colours and no force key, as before.
  ReplayScene plain(r, rig, {}, 320, 240);
  plain.build(0.04, s);
  EXPECT_EQ(s.tubes[0].colour, style::body_colour(0));
  EXPECT_FALSE(has_label(s, "axial force [N]"));
  EXPECT_EQ(plain.force_scale_N(), 0.0);
  std::filesystem::remove(path);
}

TEST(ReplaySceneForces, MemberKIsEdgeEOfSubmoduleSAsTheTrussNumbersThem) {
  // Member 6 s + e between vertices j < k of submodule s, e over (0,1) (0,2) (0,3) (1,2) (1,3)
  // (2,3); vertex j of submodule s at its centre plus one lattice step along p_j, relative to
  // the module's centre: checked on module 2 of a 1-assembly, any module's frame being the same.
  const auto header = testing::test_header(1);
  const std::string path = testing::write_replay_with_forces(
      "forces_order", header, testing::level_modules({{0.5, -0.25, 2}}, 1400.0),
      [](int) { return std::vector<float>(kMembers, 1.0f); });
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  SceneOptions options;
  options.member_forces = true;
  ReplayScene builder(r, rig, options, 320, 240);
  Scene s;
  builder.build(0.0, s);
  ASSERT_EQ(s.tubes.size(), kMembers);
  const double unit_m = assembly::circumradius_m(header.submodule_edge_m);
  const assembly::ModuleId module{2};
  const Eigen::Vector3d centre = assembly::module_centre_lattice(module, 1).position(unit_m);
  const Eigen::Vector3f at(0.5f, -0.25f, 2.0f);
  const int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (int sub = 0; sub < 4; ++sub) {
    for (int e = 0; e < 6; ++e) {
      const auto vertex = [&](int j) -> Eigen::Vector3f {
        assembly::LatticePoint v = assembly::submodule_centre_lattice(module, 1, sub);
        v.add(j, 1);
        return at + (v.position(unit_m) - centre).cast<float>();
      };
      const Eigen::Vector3f a = vertex(edges[e][0]), b = vertex(edges[e][1]);
      const Tube& t = s.tubes[static_cast<std::size_t>(6 * sub + e)];
      const bool same = ((t.a - a).norm() < 1e-5f && (t.b - b).norm() < 1e-5f) || ((t.a - b).norm() < 1e-5f && (t.b - a).norm() < 1e-5f);
      EXPECT_TRUE(same) << "member " << 6 * sub + e;
    }
  }
  std::filesystem::remove(path);
}

TEST(ReplaySceneForces, TheLayerOfAReplayWithoutForcesIsRefused) {
  const std::string path = testing::write_replay("no_forces", testing::test_header(1), testing::level_modules({{0, 0, 1}}, 1400.0));
  const engine::ReplayReader r(path);
  const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), 320, 240);
  SceneOptions options;
  options.member_forces = true;
  try {
    ReplayScene builder(r, rig, options, 320, 240);
    ADD_FAILURE() << "a forces layer without forces was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), path + ": the replay holds no member forces to draw");
  }
  std::filesystem::remove(path);
}

// Distance from p to the segment a-b.
float to_segment(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  const Eigen::Vector2f e = b - a;
  const float u = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0f, 1.0f);
  return (p - a - u * e).norm();
}

// Drawn on Mesa's software EGL: one module with every member at 0 N (white), then with member
// 0 (submodule 0's edge 0-1) pulled at +80 N and member 23 (submodule 3's edge 2-3) pushed at
// -80 N. Only the pixels of those two tubes change: red-ish along the first, blue-ish along the
// second, nowhere else.
TEST(ReplaySceneForces, TensionIsDrawnRedAndCompressionBlueWhereTheMembersAre) {
  EglContext context;
  constexpr int w = 640, h = 480;
  const auto header = testing::test_header(1);
  const testing::TestFrame frame = testing::level_modules({{0, 0, 1}}, 1400.0);
  constexpr std::size_t kPulled = 0, kPushed = 23;
  std::vector<float> loaded(kMembers, 0.0f);
  loaded[kPulled] = 80.0f;
  loaded[kPushed] = -80.0f;
  const std::string zero_path = testing::write_replay_with_forces(
      "forces_zero", header, frame, [](int) { return std::vector<float>(kMembers, 0.0f); }, 1);
  const std::string loaded_path = testing::write_replay_with_forces("forces_loaded", header, frame, [&](int) { return loaded; }, 1);
  Renderer renderer({w, h, AntiAliasing::None});
  const auto draw = [&](const std::string& path, Scene& scene) {
    const engine::ReplayReader r(path);
    const CameraRig rig(r, CameraMode::Fixed, 0.0, r.duration_s(), w, h);
    SceneOptions o;
    o.overlay = o.trails = o.flashes = false;
    o.member_forces = true;
    ReplayScene builder(r, rig, o, w, h);
    builder.build(0.0, scene);
    scene.labels.clear();  // the force key's numbers differ (0 and 80 N): compare the 3D scene
    scene.panels.clear();
    std::vector<std::uint8_t> rgb;
    renderer.draw(scene, rgb);
    return rgb;
  };
  Scene zero_scene, loaded_scene;
  const std::vector<std::uint8_t> before = draw(zero_path, zero_scene), after = draw(loaded_path, loaded_scene);
  if (const char* dir = std::getenv("FTASIM_RENDER_TEST_DUMP")) write_png(std::string(dir) + "/forces_loaded.png", {w, h, after});
  const auto projected = [&](const Eigen::Vector3f& p) { return project(loaded_scene.camera, w, h, p).pixel; };
  const Tube& pulled = loaded_scene.tubes[kPulled];
  const Tube& pushed = loaded_scene.tubes[kPushed];
  const Eigen::Vector2f pa = projected(pulled.a), pb = projected(pulled.b), qa = projected(pushed.a), qb = projected(pushed.b);
  // The tube's half-width on screen, and a pixel of margin for the rasteriser.
  const float reach_px = (projected(pulled.a + Eigen::Vector3f(0, 0, pulled.radius_m)) - pa).norm() + 2.0f;
  int red = 0, blue = 0, stray = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * w + x);
      if (after[i] == before[i] && after[i + 1] == before[i + 1] && after[i + 2] == before[i + 2]) continue;
      const int r = after[i], g = after[i + 1], b = after[i + 2];
      const Eigen::Vector2f p(x + 0.5f, y + 0.5f);
      const bool on_pulled = to_segment(p, pa, pb) <= reach_px, on_pushed = to_segment(p, qa, qb) <= reach_px;
      const bool reddish = r > g + 60 && r > b + 50, bluish = b > r + 60 && b > g + 20;
      if (on_pulled && !on_pushed) {
        red += reddish;
        EXPECT_FALSE(bluish) << x << "," << y;
      } else if (on_pushed && !on_pulled) {
        blue += bluish;
        EXPECT_FALSE(reddish) << x << "," << y;
      } else if (!on_pulled && !on_pushed) {
        ++stray;
      }
    }
  }
  // Each tube is tens of pixels long and a few wide.
  EXPECT_GT(red, 40);
  EXPECT_GT(blue, 40);
  EXPECT_EQ(stray, 0);
  std::filesystem::remove(zero_path);
  std::filesystem::remove(loaded_path);
}

}  // namespace
}  // namespace ftasim::render
