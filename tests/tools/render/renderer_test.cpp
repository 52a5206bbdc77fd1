// Pixel tests of tools/render/renderer on Mesa's software EGL: what is drawn lands where the CPU's projection says (modules, rotors, obstacles and their shadows).
#include "tools/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <cstdlib>
#include <limits>
#include <set>

#include <tuple>

#include <gtest/gtest.h>

#include "assembly/tetrahedron.h"
#include "tests/tools/render/test_replay.h"
#include "tools/render/camera_rig.h"
#include "tools/render/egl_context.h"
#include "tools/render/png_file.h"
#include "tools/render/replay_scene.h"
#include "tools/render/style.h"

namespace ftasim::render {
namespace {

using testing::bad_values_replay;
using testing::level_modules;
using testing::test_header;
using testing::write_replay;

constexpr int kW = 320, kH = 240;

// One EGL context for the whole test program (making one costs about 0.3 s on llvmpipe).
EglContext& context() {
  static EglContext c;
  return c;
}

Rgba pixel(const std::vector<std::uint8_t>& rgb, int width, int x, int y) {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2], 255};
}

bool same_rgb(const Rgba& a, const Rgba& b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

// A picture has content when it holds more than one colour: an all-background (or all one
// colour) frame means nothing was drawn, and must fail.
bool has_content(const std::vector<std::uint8_t>& rgb) {
  for (std::size_t i = 3; i < rgb.size(); i += 3) {
    if (rgb[i] != rgb[0] || rgb[i + 1] != rgb[1] || rgb[i + 2] != rgb[2]) return true;
  }
  return false;
}

// FTASIM_RENDER_TEST_DUMP=DIR keeps each test's frame as DIR/<name>.png, to look at.
void dump(const std::string& name, const std::vector<std::uint8_t>& rgb, int width, int height) {
  if (const char* dir = std::getenv("FTASIM_RENDER_TEST_DUMP")) write_png(std::string(dir) + "/" + name + ".png", {width, height, rgb});
}

struct Built {
  std::unique_ptr<engine::ReplayReader> replay;
  std::unique_ptr<CameraRig> rig;
  std::unique_ptr<ReplayScene> scene_builder;
  Scene scene;
};

// The scene of a replay's last frame, with a fixed camera, and only the module itself: no
// ground, grid, shadows, trails, flashes or overlay.
Built module_only(const std::string& path, CameraMode mode, int w = kW, int h = kH) {
  Built b;
  b.replay = std::make_unique<engine::ReplayReader>(path);
  b.rig = std::make_unique<CameraRig>(*b.replay, mode, 0.0, b.replay->duration_s(), w, h);
  SceneOptions o;
  o.overlay = o.trails = o.flashes = false;
  b.scene_builder = std::make_unique<ReplayScene>(*b.replay, *b.rig, o, w, h);
  b.scene_builder->build(b.replay->duration_s(), b.scene);
  b.scene.ground_half_extent_m = 0.0f;
  b.scene.lines.clear();
  b.scene.shadows.clear();
  return b;
}

// Distance from p to the convex polygon (0 inside); the polygon's corners in order.
float distance_to_convex(const Eigen::Vector2f& p, const std::vector<Eigen::Vector2f>& poly) {
  bool inside = true;
  float best = 1e30f;
  const std::size_t n = poly.size();
  // Orientation of the polygon.
  float area = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % n];
    area += a.x() * b.y() - b.x() * a.y();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2f a = poly[i], b = poly[(i + 1) % n], e = b - a, d = p - a;
    const float cross = e.x() * d.y() - e.y() * d.x();
    if ((area > 0 && cross < 0) || (area < 0 && cross > 0)) inside = false;
    const float u = std::clamp(d.dot(e) / e.squaredNorm(), 0.0f, 1.0f);
    best = std::min(best, (d - u * e).norm());
  }
  return inside ? 0.0f : best;
}

// The convex hull of points (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2f> hull(std::vector<Eigen::Vector2f> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<Eigen::Vector2f> h(2 * pts.size());
  std::size_t k = 0;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Draws one module (meshes, or the coarse ribbons and billboards) and compares the pixels it
// covers with the CPU's projection of its vertices.
void expect_module_covers_its_projection(bool coarse) {
  context();
  const Eigen::Vector3d centroid(0.3, -0.2, 1.5);
  const auto header = test_header(1);
  const std::string path = write_replay("cover", header, level_modules({centroid}, 1400.0));
  Built b = module_only(path, CameraMode::Fixed);
  EXPECT_FALSE(b.scene.coarse);  // a module filling the view is drawn with meshes...
  b.scene.coarse = coarse;       // ...unless the test asks for the coarse forms
  Renderer r({kW, kH, AntiAliasing::None});
  std::vector<std::uint8_t> rgb;
  r.draw(b.scene, rgb);
  dump(coarse ? "cover_coarse" : "cover", rgb, kW, kH);
  if (!has_content(rgb)) {
    ADD_FAILURE() << "nothing drawn";
    return;
  }

  // The module lies within the convex hull of its four vertices: project them on the CPU.
  const float R = static_cast<float>(assembly::circumradius_m(header.module_edge_m));
  std::vector<Eigen::Vector2f> corners;
  for (const auto& p : assembly::vertex_directions()) {
    const Projected q = project(b.scene.camera, kW, kH, centroid.cast<float>() + R * p.cast<float>());
    EXPECT_TRUE(q.in_front);
    corners.push_back(q.pixel);
  }
  const std::vector<Eigen::Vector2f> outline = hull(corners);
  // Margin: the ports' balls overhang the vertices by their radius (a few pixels here) plus a pixel of rasterisation.
  const Eigen::Vector3f c = centroid.cast<float>();
  const float distance = (b.scene.camera.eye - c).norm();
  const float px_per_m = kH / (2.0f * distance * std::tan(0.5f * b.scene.camera.vertical_fov_deg * 3.14159265f / 180.0f));
  const float margin = style::kPortRadius_m * 1.5f * px_per_m + 2.0f;
  int covered = 0, outside = 0;
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (same_rgb(pixel(rgb, kW, x, y), b.scene.background)) continue;
      ++covered;
      const Eigen::Vector2f p(x + 0.5f, y + 0.5f);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      if (distance_to_convex(p, outline) > margin) ++outside;
    }
  }
  EXPECT_EQ(outside, 0) << "pixels drawn outside the module's projected outline";
  EXPECT_GT(covered, 200);
  // And the drawing reaches every side of the outline: its bounding box matches the projection's.
  Eigen::Vector2f plo(1e9f, 1e9f), phi(-1e9f, -1e9f);
  for (const auto& q : corners) {
    plo = plo.cwiseMin(q);
    phi = phi.cwiseMax(q);
  }
  EXPECT_NEAR(lo.x(), plo.x(), margin);
  EXPECT_NEAR(lo.y(), plo.y(), margin);
  EXPECT_NEAR(hi.x(), phi.x(), margin);
  EXPECT_NEAR(hi.y(), phi.y(), margin);
  std::filesystem::remove(path);
}

TEST(Renderer, ModuleCoversTheRegionItsProjectedVerticesPredict) { expect_module_covers_its_projection(false); }

TEST(Renderer, CoarseRibbonsAndBillboardsCoverItToo) { expect_module_covers_its_projection(true); }

// A stuck rotor whose fault the controller does not know: a magenta disk with one yellow bar; a
// degraded one, known: a brown disk with a black bar. Only that rotor's pixels change.
TEST(Renderer, StuckAndDegradedRotorsAreDrawnInTheirColours) {
  context();
  const Eigen::Vector3d centroid(0.0, 0.0, 1.0);
  const auto header = test_header(1);
  const auto healthy = level_modules({centroid}, 1400.0);
  const std::string healthy_path = write_replay("healthy_sd", header, healthy);
  constexpr int w = 480, h = 360;
  Built a = module_only(healthy_path, CameraMode::Top, w, h);
  Renderer r({w, h, AntiAliasing::None});
  std::vector<std::uint8_t> before;
  r.draw(a.scene, before);
  for (const auto& [flags, disk, mark] : {std::tuple{std::uint8_t(engine::kRotorStuck | engine::kRotorUndetected), style::kStuckRotor, style::kUndetectedMark},
                                          std::tuple{std::uint8_t(engine::kRotorDegraded), style::kDegradedRotor, style::kFailedCross}}) {
    auto faulty = healthy;
    faulty.flags[1] = flags;  // rotor 2
    const std::string path = write_replay("faulty_sd", header, faulty);
    Built b = module_only(path, CameraMode::Top, w, h);
    std::vector<std::uint8_t> after;
    r.draw(b.scene, after);
    const Eigen::Vector3f hub = centroid.cast<float>() +
                                Eigen::Vector3d(header.rotor_hub_m[1][0], header.rotor_hub_m[1][1], header.rotor_hub_m[1][2]).cast<float>();
    const Projected centre = project(b.scene.camera, w, h, hub);
    const Projected rim = project(b.scene.camera, w, h, hub + Eigen::Vector3f(static_cast<float>(header.rotor_radius_m), 0, 0));
    const float radius_px = (rim.pixel - centre.pixel).norm();
    int disk_px = 0, mark_px = 0, stray = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Rgba p = pixel(after, w, x, y), q = pixel(before, w, x, y);
        if (same_rgb(p, q)) continue;
        if ((Eigen::Vector2f(x + 0.5f, y + 0.5f) - centre.pixel).norm() > radius_px + 1.5f) ++stray;
        disk_px += same_rgb(p, disk);
        // The mark is shaded: near its colour, not exact.
        mark_px += std::abs(int(p[0]) - int(mark[0])) + std::abs(int(p[1]) - int(mark[1])) + std::abs(int(p[2]) - int(mark[2])) < 120;
      }
    EXPECT_EQ(stray, 0);
    EXPECT_GT(disk_px, static_cast<int>(0.4f * 3.14159f * radius_px * radius_px));
    EXPECT_GT(mark_px, 0);
    std::filesystem::remove(path);
  }
  std::filesystem::remove(healthy_path);
}

TEST(Renderer, FailedRotorIsDrawnInTheFailureColour) {
  context();
  const Eigen::Vector3d centroid(0.0, 0.0, 1.0);
  const auto header = test_header(1);
  const auto healthy = level_modules({centroid}, 1400.0);
  auto failed = healthy;
  failed.flags[1] = engine::kRotorFailed;  // rotor 2
  failed.rotor_speed_rad_s[1] = 0.0;
  const std::string healthy_path = write_replay("healthy", header, healthy), failed_path = write_replay("failed", header, failed);
  constexpr int w = 480, h = 360;
  Built a = module_only(healthy_path, CameraMode::Top, w, h), b = module_only(failed_path, CameraMode::Top, w, h);
  Renderer r({w, h, AntiAliasing::None});
  std::vector<std::uint8_t> before, after;
  r.draw(a.scene, before);
  r.draw(b.scene, after);
  dump("failed", after, w, h);
  ASSERT_TRUE(has_content(after));
  // Only rotor 2's disk changes: every changed pixel lies within its projected disk, and is the
  // failure colour or the cross over it; most of the disk's visible pixels are the failure colour.
  const Eigen::Vector3f hub = centroid.cast<float>() +
                              Eigen::Vector3d(header.rotor_hub_m[1][0], header.rotor_hub_m[1][1], header.rotor_hub_m[1][2]).cast<float>();
  const Projected centre = project(b.scene.camera, w, h, hub);
  const Projected rim = project(b.scene.camera, w, h, hub + Eigen::Vector3f(static_cast<float>(header.rotor_radius_m), 0, 0));
  const float radius_px = (rim.pixel - centre.pixel).norm();
  ASSERT_GT(radius_px, 8.0f);
  int changed = 0, failure = 0, cross = 0, stray = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Rgba p = pixel(after, w, x, y), q = pixel(before, w, x, y);
      if (same_rgb(p, q)) continue;
      ++changed;
      const float d = (Eigen::Vector2f(x + 0.5f, y + 0.5f) - centre.pixel).norm();
      if (d > radius_px + 1.5f) ++stray;
      failure += same_rgb(p, style::kFailedRotor);
      cross += std::max({p[0], p[1], p[2]}) <= 2 * style::kFailedCross[0];  // the cross is shaded: dark, not exact
    }
  }
  EXPECT_EQ(stray, 0);
  EXPECT_GT(cross, 0);
  EXPECT_GT(failure, static_cast<int>(0.4f * 3.14159f * radius_px * radius_px)) << changed << " pixels changed";
  EXPECT_EQ(failure + cross, changed) << "a changed pixel is the failure colour or its cross";
  std::filesystem::remove(healthy_path);
  std::filesystem::remove(failed_path);
}

TEST(Renderer, BackgroundAndGroundWhereNothingElseIs) {
  context();
  const auto header = test_header(1);
  const std::string path = write_replay("ground", header, level_modules({{0.0, 0.0, 1.5}}, 1400.0));
  const engine::ReplayReader replay(path);
  const CameraRig rig(replay, CameraMode::Fixed, 0.0, replay.duration_s(), kW, kH);
  SceneOptions o;
  o.overlay = false;
  ReplayScene builder(replay, rig, o, kW, kH);
  Scene scene;
  builder.build(replay.duration_s(), scene);
  // A level camera at 1.5 m looking along +y: sky above the horizon, ground below it.
  scene.camera.eye = {0.0f, -6.0f, 1.5f};
  scene.camera.target = {0.0f, 0.0f, 1.5f};
  Renderer r({kW, kH, AntiAliasing::None});
  std::vector<std::uint8_t> rgb;
  r.draw(scene, rgb);
  dump("ground", rgb, kW, kH);
  ASSERT_TRUE(has_content(rgb));
  EXPECT_TRUE(same_rgb(pixel(rgb, kW, 5, 5), style::kSky));
  EXPECT_TRUE(same_rgb(pixel(rgb, kW, kW - 5, 10), style::kSky));
  // The middle of a grid square on the ground, away from the module's shadow: the ground colour.
  for (const Eigen::Vector3f& g : {Eigen::Vector3f(-1.5f, -0.5f, 0.0f), Eigen::Vector3f(2.5f, 1.5f, 0.0f)}) {
    const Projected q = project(scene.camera, kW, kH, g);
    ASSERT_TRUE(q.in_front);
    ASSERT_TRUE(q.pixel.x() >= 0 && q.pixel.x() < kW && q.pixel.y() >= 0 && q.pixel.y() < kH) << q.pixel.transpose();
    EXPECT_TRUE(same_rgb(pixel(rgb, kW, static_cast<int>(q.pixel.x()), static_cast<int>(q.pixel.y())), style::kGround))
        << "at " << g.transpose();
  }
  std::filesystem::remove(path);
}

TEST(Renderer, AnEmptySceneIsOneColourAndTheCheckSaysSo) {
  context();
  Scene empty;
  Renderer r({64, 48, AntiAliasing::Fxaa});
  std::vector<std::uint8_t> rgb;
  r.draw(empty, rgb);
  ASSERT_EQ(rgb.size(), 64u * 48u * 3u);
  EXPECT_FALSE(has_content(rgb));  // the check every other test relies on can fail
  EXPECT_TRUE(same_rgb(pixel(rgb, 64, 10, 10), empty.background));
}

TEST(Renderer, TheSameSceneGivesTheSameBytes) {
  context();
  const auto header = test_header(4);
  const std::string path = write_replay(
      "same", header, level_modules({{0, 0, 1}, {0.6, 0, 1.2}, {0, 0.6, 1.4}, {0.6, 0.6, 1.6}}, 1500.0), 20);
  const engine::ReplayReader replay(path);
  const CameraRig rig(replay, CameraMode::Orbit, 0.0, replay.duration_s(), kW, kH);
  SceneOptions o;
  o.legend = true;
  ReplayScene builder(replay, rig, o, kW, kH);
  Scene scene;
  builder.build(0.3, scene);
  std::vector<std::uint8_t> a, b, c;
  {
    Renderer r({kW, kH, AntiAliasing::Fxaa});
    r.draw(scene, a);
    r.draw(scene, b);
  }
  Renderer r2({kW, kH, AntiAliasing::Fxaa});
  r2.draw(scene, c);
  ASSERT_TRUE(has_content(a));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  std::filesystem::remove(path);
}

TEST(Renderer, AntiAliasingChangesOnlyEdges) {
  context();
  const auto header = test_header(1);
  const std::string path = write_replay("aa", header, level_modules({{0.0, 0.0, 1.0}}, 1400.0));
  Built b = module_only(path, CameraMode::Fixed);
  std::vector<std::uint8_t> none, fxaa, msaa;
  Renderer({kW, kH, AntiAliasing::None}).draw(b.scene, none);
  Renderer({kW, kH, AntiAliasing::Fxaa}).draw(b.scene, fxaa);
  Renderer({kW, kH, AntiAliasing::Msaa4}).draw(b.scene, msaa);
  auto differing = [&](const std::vector<std::uint8_t>& x) {
    int n = 0;
    for (std::size_t i = 0; i < x.size(); i += 3) n += (x[i] != none[i] || x[i + 1] != none[i + 1] || x[i + 2] != none[i + 2]);
    return n;
  };
  int drawn = 0;
  for (std::size_t i = 0; i < none.size(); i += 3) drawn += !same_rgb({none[i], none[i + 1], none[i + 2], 255}, b.scene.background);
  for (const auto* img : {&fxaa, &msaa}) {
    const int n = differing(*img);
    EXPECT_GT(n, 0) << "anti-aliasing smooths some edge";
    EXPECT_LT(n, 3 * drawn) << "and leaves the flat background alone";
  }
  std::filesystem::remove(path);
}

TEST(Renderer, ALevelFiveAssemblyIsAHandfulOfInstancedDraws) {
  context();
  // 1024 modules on a 32 x 32 grid: the batch sizes of a level-5 assembly.
  std::vector<Eigen::Vector3d> centroids;
  for (int i = 0; i < 1024; ++i) centroids.emplace_back(0.6 * (i % 32), 0.6 * (i / 32), 2.0);
  const auto header = test_header(1024);
  const std::string path = write_replay("l5", header, level_modules(centroids, 1500.0), 2);
  const engine::ReplayReader replay(path);
  const CameraRig rig(replay, CameraMode::Fixed, 0.0, replay.duration_s(), kW, kH);
  ReplayScene builder(replay, rig, {}, kW, kH);
  Scene scene;
  builder.build(replay.duration_s(), scene);
  EXPECT_EQ(scene.tubes.size(), 24u * 1024u);
  EXPECT_EQ(scene.disks.size(), 4u * 1024u);
  EXPECT_TRUE(scene.coarse);  // members under two pixels wide: ribbons and billboards
  Renderer r({kW, kH, AntiAliasing::Fxaa});
  std::vector<std::uint8_t> rgb;
  r.draw(scene, rgb);
  EXPECT_TRUE(has_content(rgb));
  // Ground, shadows, tubes, disks, spheres, lines, glows, FXAA, overlay panels, one per font size.
  EXPECT_LE(r.last_draw_calls(), 12);
  std::filesystem::remove(path);
}

TEST(Renderer, ImpossibleSizesAreRefused) {
  context();
  EXPECT_THROW(Renderer({0, 10, AntiAliasing::None}), RenderError);
  EXPECT_THROW(Renderer({1 << 20, 10, AntiAliasing::None}), RenderError);
}


// A replay's last frame with six modules lost to NaN, infinities, 1e38 and bad quaternions, and
// rotors at NaN, +-infinite and 1e38 rad/s: drawn in every camera and anti-aliasing mode, the
// unknown speeds in their flat grey.
TEST(Renderer, ReplaysOfNaNInfinitiesAndHugeValuesRenderInEveryMode) {
  context();
  const std::string path = bad_values_replay();
  const engine::ReplayReader replay(path);
  const double t = replay.duration_s();
  for (const AntiAliasing aa : {AntiAliasing::None, AntiAliasing::Fxaa, AntiAliasing::Msaa4}) {
    Renderer r({kW, kH, aa});
    for (const CameraMode mode : {CameraMode::Fixed, CameraMode::Orbit, CameraMode::Follow, CameraMode::Top}) {
      const CameraRig rig(replay, mode, 0.0, t, kW, kH);
      SceneOptions options;
      options.legend = true;
      ReplayScene builder(replay, rig, options, kW, kH);
      Scene scene;
      builder.build(t, scene);
      std::vector<std::uint8_t> rgb;
      r.draw(scene, rgb);
      EXPECT_TRUE(has_content(rgb)) << static_cast<int>(aa) << " " << static_cast<int>(mode);
    }
  }
  // Seen from above without the overlay, module 0's three unknown rotors show their exact grey.
  constexpr int w = 640, h = 480;
  const CameraRig rig(replay, CameraMode::Top, t, t, w, h);
  SceneOptions options;
  options.overlay = options.trails = options.flashes = false;
  ReplayScene builder(replay, rig, options, w, h);
  Scene scene;
  builder.build(t, scene);
  Renderer r({w, h, AntiAliasing::None});
  std::vector<std::uint8_t> rgb;
  r.draw(scene, rgb);
  dump("unknown_rotors", rgb, w, h);
  int grey = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) grey += same_rgb(pixel(rgb, w, x, y), style::kUnknownRotor) ? 1 : 0;
  EXPECT_GT(grey, 30);
  std::filesystem::remove(path);
}

TEST(Renderer, AReplayOfOnlyLostModulesDrawsSkyAndGround) {
  context();
  testing::TestFrame f = level_modules({{0, 0, 1}}, std::numeric_limits<double>::quiet_NaN());
  f.pose[1] = std::numeric_limits<double>::infinity();
  const std::string path = write_replay("only_lost", test_header(1), f);
  const engine::ReplayReader replay(path);
  const CameraRig rig(replay, CameraMode::Fixed, 0.0, replay.duration_s(), kW, kH);
  ReplayScene builder(replay, rig, {}, kW, kH);
  Scene scene;
  builder.build(replay.duration_s(), scene);
  Renderer r({kW, kH, AntiAliasing::Fxaa});
  std::vector<std::uint8_t> rgb;
  r.draw(scene, rgb);
  dump("only_lost", rgb, kW, kH);
  // Both the sky and (most of the picture) the ground, in their own colours.
  int sky = 0, ground = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      sky += same_rgb(pixel(rgb, kW, x, y), style::kSky) ? 1 : 0;
      ground += same_rgb(pixel(rgb, kW, x, y), style::kGround) ? 1 : 0;
    }
  }
  EXPECT_GT(sky, 100);
  EXPECT_GT(ground, kW * kH / 4);
  std::filesystem::remove(path);
}

// The scene of a replay's last frame seen from `eye` towards `target`: ground, grid, shadows,
// obstacles (unless left out) and modules, without the overlay, trails and flashes.
Built seen_from(const std::string& path, const Eigen::Vector3f& eye, const Eigen::Vector3f& target, int w, int h,
                bool obstacles = true) {
  Built b;
  b.replay = std::make_unique<engine::ReplayReader>(path);
  b.rig = std::make_unique<CameraRig>(*b.replay, CameraMode::Fixed, 0.0, b.replay->duration_s(), w, h);
  SceneOptions o;
  o.overlay = o.trails = o.flashes = false;
  o.obstacles = obstacles;
  b.scene_builder = std::make_unique<ReplayScene>(*b.replay, *b.rig, o, w, h);
  b.scene_builder->build(b.replay->duration_s(), b.scene);
  b.scene.camera.eye = eye;
  b.scene.camera.target = target;
  return b;
}

engine::ReplayObstacle box_obstacle(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw_deg) {
  engine::ReplayObstacle o;
  o.centre_m = {centre.x(), centre.y(), centre.z()};
  o.size_m = {size.x(), size.y(), size.z()};
  o.yaw_deg = yaw_deg;
  return o;
}

// The pixel a world point lands on (asserted inside the image).
Rgba pixel_at(const std::vector<std::uint8_t>& rgb, const Camera& camera, int w, int h, const Eigen::Vector3f& p) {
  const Projected q = project(camera, w, h, p);
  EXPECT_TRUE(q.in_front);
  const int x = std::clamp(static_cast<int>(q.pixel.x()), 0, w - 1), y = std::clamp(static_cast<int>(q.pixel.y()), 0, h - 1);
  EXPECT_EQ(x, static_cast<int>(q.pixel.x()));
  EXPECT_EQ(y, static_cast<int>(q.pixel.y()));
  return pixel(rgb, w, x, y);
}

// A box hovering beside a module (its base at 1.3 m, so that its shadow lies apart from it on
// the screen): the frame changes where the box's corners project and where its footprint's,
// widened by the soft band, do; nowhere else. The footprint's middle is darker than the band,
// the band than the bare ground.
TEST(Renderer, AnObstacleIsDrawnWhereItStandsWithItsShadowBelow) {
  context();
  constexpr int w = 480, h = 360;
  const Eigen::Vector3d centre(0.6, 0.3, 1.6), size(0.8, 0.8, 0.6);
  constexpr double yaw_deg = 20.0;
  auto header = test_header(1);
  header.obstacles = {box_obstacle(centre, size, yaw_deg)};
  const std::string box_path = write_replay("obstacle", header, level_modules({{-1.2, 0.0, 1.0}}, 1400.0));
  // The same replay, camera and framing without the obstacle layer: only the box can make a difference.
  const Eigen::Vector3f eye(0.0f, -6.0f, 3.2f), target(0.0f, 0.0f, 0.9f);
  Built plain = seen_from(box_path, eye, target, w, h, false), boxed = seen_from(box_path, eye, target, w, h);
  ASSERT_EQ(boxed.scene.boxes.size(), 1u);
  ASSERT_TRUE(plain.scene.boxes.empty());
  Renderer r({w, h, AntiAliasing::None});
  std::vector<std::uint8_t> before, after, again;
  r.draw(plain.scene, before);
  r.draw(boxed.scene, after);
  r.draw(boxed.scene, again);
  dump("obstacle", after, w, h);
  ASSERT_TRUE(has_content(after));
  EXPECT_EQ(after, again);  // the same scene, the same bytes: the far-first order is deterministic

  // Where the box and its shadow project: the hulls of the box's 8 corners and of the shadow's
  // outer outline (the footprint widened by the soft band, half the smaller half extent).
  const Camera& cam = boxed.scene.camera;
  const float c = static_cast<float>(std::cos(yaw_deg * 3.14159265 / 180)), sn = static_cast<float>(std::sin(yaw_deg * 3.14159265 / 180));
  const auto turned = [&](float x, float y) { return Eigen::Vector2f(c * x - sn * y, sn * x + c * y); };
  const Eigen::Vector3f mid = centre.cast<float>(), half = 0.5f * size.cast<float>();
  const float band = 0.5f * std::min(half.x(), half.y());
  std::vector<Eigen::Vector2f> box_px, shadow_px;
  for (const float sx : {-1.0f, 1.0f}) {
    for (const float sy : {-1.0f, 1.0f}) {
      const Eigen::Vector2f corner = mid.head<2>() + turned(sx * half.x(), sy * half.y());
      for (const float sz : {-1.0f, 1.0f}) box_px.push_back(project(cam, w, h, {corner.x(), corner.y(), mid.z() + sz * half.z()}).pixel);
      const Eigen::Vector2f outer = mid.head<2>() + turned(sx * (half.x() + band), sy * (half.y() + band));
      shadow_px.push_back(project(cam, w, h, {outer.x(), outer.y(), 0.0f}).pixel);
    }
  }
  const std::vector<Eigen::Vector2f> box_hull = hull(box_px), shadow_hull = hull(shadow_px);
  int changed = 0, stray = 0, in_box = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (same_rgb(pixel(after, w, x, y), pixel(before, w, x, y))) continue;
      ++changed;
      const Eigen::Vector2f p(x + 0.5f, y + 0.5f);
      const float to_box = distance_to_convex(p, box_hull), to_shadow = distance_to_convex(p, shadow_hull);
      in_box += to_box == 0.0f;
      if (std::min(to_box, to_shadow) > 1.5f) ++stray;
    }
  }
  EXPECT_EQ(stray, 0) << "pixels changed away from the box and its shadow (" << changed << " changed)";
  // The box covers its whole silhouette: nearly every pixel inside the hull changed.
  float area = 0.0f;
  for (std::size_t i = 0; i < box_hull.size(); ++i) {
    const auto& a = box_hull[i];
    const auto& b = box_hull[(i + 1) % box_hull.size()];
    area += 0.5f * (a.x() * b.y() - b.x() * a.y());
  }
  EXPECT_GT(in_box, static_cast<int>(0.9f * std::abs(area))) << "of " << std::abs(area) << " pixels";
  // Seen through the box at its centre: no longer the sky or the ground behind it, and bluer
  // than red (the stone's grey-blue over the near-grey background).
  const Rgba through = pixel_at(after, cam, w, h, mid);
  EXPECT_FALSE(same_rgb(through, pixel_at(before, cam, w, h, mid)));
  EXPECT_GT(int(through[2]) - int(through[0]), 10);

  // The shadow: its middle is on the ground well apart from the box on the screen.
  const Eigen::Vector3f under(mid.x(), mid.y(), 0.0f);
  ASSERT_GT(distance_to_convex(project(cam, w, h, under).pixel, box_hull), 5.0f);
  const Eigen::Vector2f edge_dir = turned(-1.0f, 0.0f);  // towards the footprint's edge along its own -x
  const Eigen::Vector2f in_band = mid.head<2>() + (half.x() + 0.5f * band) * edge_dir;
  const Eigen::Vector3f band_point(in_band.x(), in_band.y(), 0.0f);
  const Rgba core_before = pixel_at(before, cam, w, h, under), core_after = pixel_at(after, cam, w, h, under);
  const Rgba band_before = pixel_at(before, cam, w, h, band_point), band_after = pixel_at(after, cam, w, h, band_point);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(core_after[k] + 25, core_before[k]) << "the shadow's middle is dark, channel " << k;
    EXPECT_LT(band_after[k], band_before[k]) << "the band darkens too, channel " << k;
    EXPECT_LT(core_after[k], band_after[k]) << "but less than the middle, channel " << k;
  }
  std::filesystem::remove(box_path);
}

// A module inside a box: the box is drawn translucent, after the module and without writing
// depth, so where the module is, the frame differs from the box alone (the module taken out of
// the scene) and from the module alone (the obstacle layer left out): it shows, tinted.
TEST(Renderer, AModuleInsideAnObstacleShowsThroughIt) {
  context();
  constexpr int w = 320, h = 240;
  const Eigen::Vector3d centre(0.0, 0.0, 1.0);
  auto header = test_header(1);
  header.obstacles = {box_obstacle(centre, {1.2, 1.2, 1.2}, 0.0)};
  const std::string path = write_replay("module_inside", header, level_modules({centre}, 1400.0));
  const Eigen::Vector3f eye(0.0f, -3.0f, 1.8f), target(0.0f, 0.0f, 1.0f);
  Built both = seen_from(path, eye, target, w, h), module = seen_from(path, eye, target, w, h, false);
  Scene box = both.scene, ground = module.scene;
  for (Scene* s : {&box, &ground}) {
    s->tubes.clear();
    s->disks.clear();
    s->spheres.clear();
    s->shadows.clear();
  }
  Renderer r({w, h, AntiAliasing::None});
  std::vector<std::uint8_t> both_px, module_px, box_px, ground_px;
  r.draw(both.scene, both_px);
  r.draw(module.scene, module_px);
  r.draw(box, box_px);
  r.draw(ground, ground_px);
  dump("module_inside", both_px, w, h);
  int covered = 0, shows = 0, tinted = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (same_rgb(pixel(module_px, w, x, y), pixel(ground_px, w, x, y))) continue;  // not the module's
      ++covered;
      shows += !same_rgb(pixel(both_px, w, x, y), pixel(box_px, w, x, y));
      tinted += !same_rgb(pixel(both_px, w, x, y), pixel(module_px, w, x, y));
    }
  }
  ASSERT_GT(covered, 200);
  EXPECT_GT(shows, covered * 9 / 10) << "the module shows through the box";
  EXPECT_GT(tinted, covered * 9 / 10) << "and the box is drawn over it";
  std::filesystem::remove(path);
}

TEST(GlLimits, ThisGlDrawsTheDocumentedMaximum) {
  // docs/rendering.md allows 8192 x 8192: llvmpipe (16384) and NVIDIA (32768) both draw it.
  context();  // the one context of this program
  const GlLimits limits = gl_limits();
  EXPECT_GE(limits.renderbuffer_px, 8192);
  EXPECT_GE(std::min(limits.viewport_width_px, limits.viewport_height_px), 8192);
  EXPECT_GE(limits.texture_px, 2048);
  EXPECT_EQ(image_size_problem(8192, 8192, limits), std::nullopt);
}

}  // namespace
}  // namespace ftasim::render
