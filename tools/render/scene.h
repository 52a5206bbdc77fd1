// What one rendered frame shows, as batches of instanced primitives: the renderer draws batches, layers fill them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ftasim::render {

using Rgba = std::array<std::uint8_t, 4>;  // sRGB, alpha 255 = opaque

// Primitives in world coordinates [m] (z up). Each batch is drawn with one instanced draw
// call, whatever its size, so a 1024-module assembly costs a handful of calls.
struct Tube {      // a shaded cylinder from a to b
  Eigen::Vector3f a, b;
  float radius_m;
  Rgba colour;
};
struct Disk {      // a flat two-sided disk, e.g. a rotor's swept area
  Eigen::Vector3f centre, normal;
  float radius_m;
  Rgba colour;
  bool lit = true;  // false: drawn in its exact colour whatever the light (signal colours: a failed rotor)
};
struct Sphere {    // a shaded ball; translucent ones (alpha < 255) go to Scene::glows
  Eigen::Vector3f centre;
  float radius_m;
  Rgba colour;
};
struct Box {       // a lit box: its centre, half its lengths along its own axes, turned by yaw_rad about +z
  Eigen::Vector3f centre, half_size_m;
  float yaw_rad;
  Rgba colour;
};
struct Cylinder {  // a lit cylinder closed at both ends, from the centre of its base a to that of its top b
  Eigen::Vector3f a, b;
  float radius_m;
  Rgba colour;
};
inline constexpr int kCylinderSides = 32;  // a Cylinder's mesh is this prism (a layer outlining one uses it too)
struct LineVertex {  // GL_LINES pairs, one pixel wide: grid, trails, planned paths; or GL_TRIANGLES triples (ground_shadows)
  Eigen::Vector3f p;
  Rgba colour;
};
// Screen-space text, in pixels from the top-left corner (the baseline of the first line at y_px).
struct Label {
  int x_px = 0, y_px = 0;
  std::string text;
  Rgba colour{255, 255, 255, 255};
  int size_px = 16;
  Rgba box{0, 0, 0, 0};  // alpha > 0: a panel behind the whole text block, pad_px around it
  int pad_px = 0;
};
// A screen-space filled rectangle behind labels (overlay panels, legend swatches).
struct Panel {
  int x_px = 0, y_px = 0, width_px = 0, height_px = 0;
  Rgba colour{0, 0, 0, 160};
};

struct Camera {
  Eigen::Vector3f eye{3.0f, -3.0f, 2.0f};
  Eigen::Vector3f target{0.0f, 0.0f, 1.0f};
  Eigen::Vector3f up{0.0f, 0.0f, 1.0f};
  float vertical_fov_deg = 40.0f;
  float near_m = 0.05f, far_m = 500.0f;
};

// One frame's content. Layers append to the batches; a later overlay (member forces, say) is
// another layer filling the same batches, not a new renderer.
struct Scene {
  Camera camera;
  Rgba background{208, 220, 232, 255};
  Rgba ground{236, 236, 230, 255};
  float ground_half_extent_m = 0.0f;  // a square at z = 0 around the origin; 0: no ground
  // Coarse forms for scenes whose parts are a pixel or two across, where meshes cost triangles
  // nobody can see (a level-5 assembly): tubes as camera-facing ribbons and balls as billboards,
  // two triangles each, shaded as if round; disks as hexagons. On llvmpipe every triangle costs
  // about 0.3 us of single-threaded set-up, so a level-5 frame drops from 340 000 to 90 000.
  bool coarse = false;
  std::vector<Tube> tubes;
  std::vector<Disk> disks;
  std::vector<Sphere> spheres;
  std::vector<Disk> shadows;  // translucent, on the ground under each module, drawn before the solids
  std::vector<LineVertex> ground_shadows;  // translucent triangles on the ground (obstacles' shadows), drawn with `shadows`
  std::vector<Sphere> glows;  // translucent, drawn without depth writes after the lines (event flashes)
  // Translucent obstacles, drawn last without depth writes (what is behind or inside one shows
  // through it), far to near and back faces before front faces.
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<LineVertex> lines;
  std::vector<Panel> panels;  // drawn over the 3-D scene, before labels
  std::vector<Label> labels;

  // Keeps every batch's capacity: building frame after frame allocates only while batches grow.
  void clear() {
    tubes.clear();
    disks.clear();
    spheres.clear();
    shadows.clear();
    ground_shadows.clear();
    glows.clear();
    boxes.clear();
    cylinders.clear();
    lines.clear();
    panels.clear();
    labels.clear();
  }
};

// The view and projection of a camera for an image of width x height (OpenGL clip space).
Eigen::Matrix4f view_matrix(const Camera& camera);
Eigen::Matrix4f projection_matrix(const Camera& camera, int width_px, int height_px);
// Where a world point lands in the image, in pixels from the top-left (x right, y down), and
// whether it is in front of the camera: the CPU's projection, which tests compare pixels with.
struct Projected {
  Eigen::Vector2f pixel;
  bool in_front = false;
};
Projected project(const Camera& camera, int width_px, int height_px, const Eigen::Vector3f& p_W);

}  // namespace ftasim::render
