// Tests of tools/render/truss_scene: the scene's parts and framing, its force key, and a drawn truss showing both ends of the ramp where its members carry them.
#include "tools/render/truss_scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/truss.h"
#include "assembly/truss_loads.h"
#include "assembly/truss_solve.h"
#include "assembly/tube_section.h"
#include "tools/render/egl_context.h"
#include "tools/render/renderer.h"

namespace ftasim::render {
namespace {

struct Solved {
  assembly::Truss truss;
  std::vector<double> force;
};
Solved rest(int level) {
  const assembly::ModuleSpec spec;
  Solved s{assembly::assembly_truss(spec.geometry.submodule_edge_m, level), {}};
  const assembly::TrussSolver solver(s.truss, assembly::tube_section(spec.tube).axial_stiffness_N, assembly::base_supports(s.truss, level));
  s.force = solver.solve(assembly::truss_load_case(spec, level, s.truss, assembly::TrussCase::Rest, 0.0).joint_load_N).axial_force_N;
  return s;
}

// One tube per member in its force's colour, one ball per joint, the lowest on the ground, and
// every joint inside the camera's field.
TEST(TrussScene, EveryMemberAndJointIsThereStandingOnTheGroundInView) {
  const Solved s = rest(1);
  const Scene scene = truss_scene(s.truss.joints_m, s.truss.members, s.force, "title", 1280, 720);
  ASSERT_EQ(scene.tubes.size(), s.truss.members.size());
  EXPECT_EQ(scene.spheres.size(), s.truss.joints_m.size());
  double scale = 0.0;
  for (const double f : s.force) scale = std::max(scale, std::abs(f));
  float lowest = 1e9f;
  for (std::size_t m = 0; m < scene.tubes.size(); ++m) {
    EXPECT_EQ(scene.tubes[m].colour, force_colour(s.force[m], scale));
    lowest = std::min({lowest, scene.tubes[m].a.z(), scene.tubes[m].b.z()});
  }
  EXPECT_NEAR(lowest, 0.0f, 1e-6f);
  // The ramp's key in the bottom right, its ends the largest force in either sense.
  EXPECT_TRUE(std::any_of(scene.labels.begin(), scene.labels.end(),
                          [&](const Label& l) { return l.text == fmt::format("tension +{:.3g}", scale); }));
  // In the camera's own axes: every joint within the half-fields, vertically and (16:9) horizontally.
  const Eigen::Vector3f forward = (scene.camera.target - scene.camera.eye).normalized();
  const Eigen::Vector3f right = forward.cross(scene.camera.up).normalized(), up = right.cross(forward);
  const float half = std::tan(scene.camera.vertical_fov_deg / 2.0f * 3.14159265f / 180.0f);
  for (const auto& ball : scene.spheres) {
    const Eigen::Vector3f d = ball.centre - scene.camera.eye;
    ASSERT_GT(d.dot(forward), 0.0f);
    EXPECT_LT(std::abs(d.dot(up) / d.dot(forward)), half);
    EXPECT_LT(std::abs(d.dot(right) / d.dot(forward)), half * 1280.0f / 720.0f);
  }
}

// Drawn: standing on its corners the 1-assembly has members in tension and in compression, so
// the frame holds pixels near both ends of the ramp.
TEST(TrussScene, ADrawnTrussShowsTensionAndCompression) {
  const Solved s = rest(1);
  EglContext context;
  Renderer renderer({640, 360, AntiAliasing::None});
  std::vector<std::uint8_t> rgb;
  renderer.draw(truss_scene(s.truss.joints_m, s.truss.members, s.force, "t", 640, 360), rgb);
  int reddish = 0, bluish = 0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const int r = rgb[i], g = rgb[i + 1], b = rgb[i + 2];
    reddish += r > 140 && g < 90 && b < 100;
    bluish += b > 130 && r < 90 && g < 140;
  }
  EXPECT_GT(reddish, 20);
  EXPECT_GT(bluish, 20);
}

}  // namespace
}  // namespace ftasim::render
