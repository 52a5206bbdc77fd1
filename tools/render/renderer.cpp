// Draws a Scene offscreen with OpenGL ES 3: one instanced draw per batch, FXAA or 4x multisampling, pixels read back as RGB8.
#include "tools/render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <stdexcept>

#include <GLES3/gl3.h>
#include <fmt/format.h>

#include "tools/render/egl_context.h"
#include "tools/render/font_atlas.h"
#include "tools/render/fxaa.h"

namespace ftasim::render {
namespace {

// Instance data as the GPU reads it: a.xyz a point, a.w a radius; b.xyz the tube's far end or
// the disk's normal; colour as four normalised bytes.
struct GpuInstance {
  float a[4];
  float b[4];
  std::uint8_t colour[4];
};
static_assert(sizeof(GpuInstance) == 36);

struct GpuLineVertex {
  float p[3];
  std::uint8_t colour[4];
};
static_assert(sizeof(GpuLineVertex) == 16);

struct GpuOverlayVertex {
  float pixel[2];
  float uv[2];
  std::uint8_t colour[4];
  float textured;
};

constexpr const char* kMeshVertex = R"(#version 300 es
layout(location = 0) in vec3 v_pos;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec4 i_a;
layout(location = 3) in vec4 i_b;
layout(location = 4) in vec4 i_colour;
uniform mat4 u_view_proj;
uniform vec3 u_eye;
uniform vec3 u_right;  // the camera's axes in the world, for balls drawn as billboards
uniform vec3 u_up;
// 0 tube, 1 disk, 2 ball (meshes); 3 tube as a ribbon facing the camera, 4 ball as a billboard
// (the coarse forms: two triangles each, shaded in the fragment shader as if round); 5 box (the
// unit cube scaled by i_b.xyz and turned by i_a.w about +z; a closed cylinder is a tube's kind).
uniform highp int u_kind;
out vec3 f_normal;
out vec4 f_colour;
out vec3 f_pos;
out float f_flat;
out vec2 f_round;     // ribbon: (across, 0); billboard: (x, y) in the ball's radius
out vec3 f_across;    // ribbon: the world direction across it
void main() {
  float r = i_a.w;
  f_flat = u_kind == 1 ? i_b.w : 0.0;
  f_round = vec2(0.0);
  f_across = vec3(0.0);
  vec3 p;
  vec3 n;
  if (u_kind == 2) {
    p = i_a.xyz + r * v_pos;
    n = v_normal;
  } else if (u_kind == 3) {
    vec3 axis = i_b.xyz - i_a.xyz;
    vec3 mid = i_a.xyz + 0.5 * axis;
    vec3 across = cross(axis, u_eye - mid);
    float l = length(across);
    across = l > 0.0 ? across / l : vec3(1.0, 0.0, 0.0);
    p = i_a.xyz + v_pos.z * axis + r * v_pos.x * across;
    n = across;
    f_round = vec2(v_pos.x, 0.0);
    f_across = across;
  } else if (u_kind == 4) {
    p = i_a.xyz + r * (v_pos.x * u_right + v_pos.y * u_up);
    n = normalize(u_eye - i_a.xyz);
    f_round = v_pos.xy;
  } else if (u_kind == 5) {
    float c = cos(i_a.w), s = sin(i_a.w);
    vec3 q = v_pos * i_b.xyz;
    p = i_a.xyz + vec3(c * q.x - s * q.y, s * q.x + c * q.y, q.z);
    n = vec3(c * v_normal.x - s * v_normal.y, s * v_normal.x + c * v_normal.y, v_normal.z);
  } else {
    vec3 axis = u_kind == 0 ? i_b.xyz - i_a.xyz : i_b.xyz;
    float len = length(axis);
    vec3 w = len > 0.0 ? axis / len : vec3(0.0, 0.0, 1.0);
    vec3 t = abs(w.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 u = normalize(cross(t, w));
    vec3 v = cross(w, u);
    p = i_a.xyz + r * (v_pos.x * u + v_pos.y * v) + (u_kind == 0 ? v_pos.z * len : 0.0) * w;
    n = v_normal.x * u + v_normal.y * v + v_normal.z * w;
  }
  f_normal = n;
  f_colour = i_colour;
  f_pos = p;
  gl_Position = u_view_proj * vec4(p, 1.0);
}
)";

// A key light from over the camera's shoulder, a sky term that lightens upward faces, ambient.
constexpr const char* kMeshFragment = R"(#version 300 es
precision highp float;
in vec3 f_normal;
in vec4 f_colour;
in vec3 f_pos;
in float f_flat;
in vec2 f_round;
in vec3 f_across;
uniform vec3 u_eye;
uniform vec3 u_light;
uniform vec3 u_right;
uniform vec3 u_up;
uniform int u_lit;
uniform highp int u_kind;
out vec4 o_colour;
void main() {
  vec3 toward = normalize(u_eye - f_pos);
  vec3 n;
  if (u_kind == 3) {
    // Across a ribbon, the normal of the tube it stands for.
    float s = clamp(f_round.x, -1.0, 1.0);
    n = s * normalize(f_across) + sqrt(1.0 - s * s) * toward;
  } else if (u_kind == 4) {
    float d2 = dot(f_round, f_round);
    if (d2 > 1.0) discard;  // the billboard's corners: outside the ball
    n = f_round.x * u_right + f_round.y * u_up + sqrt(1.0 - d2) * toward;
  } else {
    n = normalize(f_normal);
    if (dot(n, toward) < 0.0) n = -n;  // two-sided: disks are seen from both faces
  }
  float key = max(dot(n, u_light), 0.0);
  float sky = 0.5 + 0.5 * n.z;
  float l = (u_lit == 1 && f_flat < 0.5) ? 0.30 + 0.55 * key + 0.25 * sky : 1.0;
  o_colour = vec4(min(f_colour.rgb * l, vec3(1.0)), f_colour.a);
}
)";

constexpr const char* kLineVertex = R"(#version 300 es
layout(location = 0) in vec3 v_pos;
layout(location = 1) in vec4 v_colour;
uniform mat4 u_view_proj;
out vec4 f_colour;
void main() {
  f_colour = v_colour;
  gl_Position = u_view_proj * vec4(v_pos, 1.0);
}
)";

constexpr const char* kFlatFragment = R"(#version 300 es
precision mediump float;
in vec4 f_colour;
out vec4 o_colour;
void main() { o_colour = f_colour; }
)";

constexpr const char* kOverlayVertex = R"(#version 300 es
layout(location = 0) in vec2 v_pixel;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in vec4 v_colour;
layout(location = 3) in float v_textured;
uniform vec2 u_screen;
out vec2 f_uv;
out vec4 f_colour;
out float f_textured;
void main() {
  f_uv = v_uv;
  f_colour = v_colour;
  f_textured = v_textured;
  gl_Position = vec4(2.0 * v_pixel.x / u_screen.x - 1.0, 1.0 - 2.0 * v_pixel.y / u_screen.y, 0.0, 1.0);
}
)";

constexpr const char* kOverlayFragment = R"(#version 300 es
precision mediump float;
in vec2 f_uv;
in vec4 f_colour;
in float f_textured;
uniform sampler2D u_atlas;
out vec4 o_colour;
void main() {
  float coverage = f_textured > 0.5 ? texture(u_atlas, f_uv).r : 1.0;
  o_colour = vec4(f_colour.rgb, f_colour.a * coverage);
}
)";

GLuint compile(GLenum kind, const char* source, const char* name) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok == GL_FALSE) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw RenderError(fmt::format("the {} shader does not compile: {}", name, log));
  }
  return s;
}

GLuint link(const char* vertex, const char* fragment, const char* name) {
  const GLuint p = glCreateProgram();
  const GLuint v = compile(GL_VERTEX_SHADER, vertex, name), f = compile(GL_FRAGMENT_SHADER, fragment, name);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (ok == GL_FALSE) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw RenderError(fmt::format("the {} program does not link: {}", name, log));
  }
  return p;
}

struct Mesh {
  GLuint vao = 0, vertices = 0, indices = 0;
  GLsizei index_count = 0;
};

struct MeshData {
  std::vector<float> vertices;  // x y z nx ny nz
  std::vector<std::uint16_t> indices;
  void vertex(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    vertices.insert(vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
  }
};

// The side of a unit cylinder along +z from z = 0 to 1, radius 1: `sides` flat faces, each two
// triangles counter-clockwise seen from outside.
void add_cylinder_sides(MeshData& m, int sides) {
  const auto first = static_cast<std::uint16_t>(m.vertices.size() / 6);
  for (int i = 0; i < sides; ++i) {
    const float a = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(sides);
    const Eigen::Vector3f n(std::cos(a), std::sin(a), 0.0f);
    m.vertex(n, n);
    m.vertex(n + Eigen::Vector3f::UnitZ(), n);
  }
  for (int i = 0; i < sides; ++i) {
    const auto b0 = static_cast<std::uint16_t>(first + 2 * i), b1 = static_cast<std::uint16_t>(first + 2 * ((i + 1) % sides));
    m.indices.insert(m.indices.end(), {b0, b1, static_cast<std::uint16_t>(b0 + 1), b1, static_cast<std::uint16_t>(b1 + 1),
                                       static_cast<std::uint16_t>(b0 + 1)});
  }
}

// A unit open cylinder along +z from z = 0 to 1, radius 1 (members are thin: no caps).
MeshData tube_mesh(int sides) {
  MeshData m;
  add_cylinder_sides(m, sides);
  return m;
}

// A unit cylinder along +z from z = 0 to 1, radius 1, closed by its two end disks; every face
// counter-clockwise seen from outside, so that culling can draw its far side before its near one.
MeshData closed_cylinder_mesh(int sides) {
  MeshData m;
  add_cylinder_sides(m, sides);
  // The end disks: a centre and a rim of their own (their normal is the axis, not the side's).
  for (const float z : {0.0f, 1.0f}) {
    const Eigen::Vector3f normal(0.0f, 0.0f, z > 0.5f ? 1.0f : -1.0f);
    const auto centre = static_cast<std::uint16_t>(m.vertices.size() / 6);
    m.vertex({0.0f, 0.0f, z}, normal);
    for (int i = 0; i < sides; ++i) {
      const float a = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(sides);
      m.vertex({std::cos(a), std::sin(a), z}, normal);
    }
    for (int i = 0; i < sides; ++i) {
      const auto r0 = static_cast<std::uint16_t>(centre + 1 + i), r1 = static_cast<std::uint16_t>(centre + 1 + (i + 1) % sides);
      if (z > 0.5f)
        m.indices.insert(m.indices.end(), {centre, r0, r1});
      else
        m.indices.insert(m.indices.end(), {centre, r1, r0});
    }
  }
  return m;
}

// The cube from -1 to 1 on each axis, four corners and one normal per face, each face
// counter-clockwise seen from outside.
MeshData box_mesh() {
  MeshData m;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float side : {-1.0f, 1.0f}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = side;
      // Two axes spanning the face, u x v = n.
      Eigen::Vector3f u = Eigen::Vector3f::Zero();
      u[(axis + 1) % 3] = 1.0f;
      const Eigen::Vector3f v = n.cross(u);
      const auto first = static_cast<std::uint16_t>(m.vertices.size() / 6);
      for (const auto& [a, b] : std::array<std::pair<float, float>, 4>{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}})
        m.vertex(n + a * u + b * v, n);
      m.indices.insert(m.indices.end(), {first, static_cast<std::uint16_t>(first + 1), static_cast<std::uint16_t>(first + 2),
                                         first, static_cast<std::uint16_t>(first + 2), static_cast<std::uint16_t>(first + 3)});
    }
  }
  return m;
}

// A quad of two triangles, x and (y or z) in -1..1 or 0..1: the ribbon (x across, z along) and the billboard (x, y).
MeshData quad_mesh(bool ribbon) {
  MeshData m;
  for (const auto& [x, t] : std::array<std::pair<float, float>, 4>{{{-1, 0}, {1, 0}, {1, 1}, {-1, 1}}}) {
    const float y = ribbon ? 0.0f : 2.0f * t - 1.0f, z = ribbon ? t : 0.0f;
    m.vertex({x, y, z}, Eigen::Vector3f::UnitZ());
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

// A unit disk in the xy plane, normal +z.
MeshData disk_mesh(int segments) {
  MeshData m;
  m.vertex(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ());
  for (int i = 0; i < segments; ++i) {
    const float a = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(segments);
    m.vertex({std::cos(a), std::sin(a), 0.0f}, Eigen::Vector3f::UnitZ());
  }
  for (int i = 0; i < segments; ++i) {
    m.indices.insert(m.indices.end(), {0, static_cast<std::uint16_t>(1 + i), static_cast<std::uint16_t>(1 + (i + 1) % segments)});
  }
  return m;
}

// A unit icosphere: the icosahedron with each face split into four, projected onto the sphere.
MeshData sphere_mesh() {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Eigen::Vector3f> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& v : p) v.normalize();
  std::map<std::pair<int, int>, int> midpoint;
  auto mid = [&](int a, int b) {
    const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
    if (auto it = midpoint.find(key); it != midpoint.end()) return it->second;
    p.push_back((p[static_cast<std::size_t>(a)] + p[static_cast<std::size_t>(b)]).normalized());
    return midpoint[key] = static_cast<int>(p.size()) - 1;
  };
  std::vector<std::array<int, 3>> finer;
  for (const auto& f : faces) {
    const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
    finer.insert(finer.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
  }
  MeshData m;
  for (const auto& v : p) m.vertex(v, v);
  for (const auto& f : finer) {
    for (int i : f) m.indices.push_back(static_cast<std::uint16_t>(i));
  }
  return m;
}

void check_framebuffer(const char* what) {
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw RenderError(fmt::format("the {} framebuffer is incomplete (0x{:x})", what, status));
  }
}

// A pixel coordinate as an index 0..limit: clamped while still a float, so that a label far off
// the image (or a NaN from a layer's arithmetic, taken as 0) never reaches an out-of-range cast.
int pixel_index(float v, int limit) {
  if (!(v > 0.0f)) return 0;
  return v >= static_cast<float>(limit) ? limit : static_cast<int>(v);
}

void set_view_proj(GLuint program, const Eigen::Matrix4f& m) {
  glUniformMatrix4fv(glGetUniformLocation(program, "u_view_proj"), 1, GL_FALSE, m.data());  // Eigen: column-major
}

}  // namespace

GlLimits gl_limits() {
  GlLimits limits;
  GLint viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &limits.renderbuffer_px);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &limits.texture_px);
  limits.viewport_width_px = viewport[0];
  limits.viewport_height_px = viewport[1];
  return limits;
}

std::optional<std::string> image_size_problem(int width_px, int height_px, const GlLimits& limits) {
  if (width_px < 1 || height_px < 1) return fmt::format("an image of {} x {} pixels is empty", width_px, height_px);
  if (width_px > limits.renderbuffer_px || height_px > limits.renderbuffer_px) {
    return fmt::format("this OpenGL draws images of at most {0} x {0} pixels (GL_MAX_RENDERBUFFER_SIZE)",
                       limits.renderbuffer_px);
  }
  if (width_px > limits.viewport_width_px || height_px > limits.viewport_height_px) {
    return fmt::format("this OpenGL draws images of at most {} x {} pixels (GL_MAX_VIEWPORT_DIMS)",
                       limits.viewport_width_px, limits.viewport_height_px);
  }
  return std::nullopt;
}

AntiAliasing anti_aliasing_of(const std::string& name) {
  if (name == "fxaa") return AntiAliasing::Fxaa;
  if (name == "msaa") return AntiAliasing::Msaa4;
  if (name == "none") return AntiAliasing::None;
  throw std::invalid_argument("--aa: expected fxaa, msaa or none, got '" + name + "'");
}

struct Renderer::Gl {
  GLuint mesh_program = 0, line_program = 0, overlay_program = 0;
  Mesh tube, disk, sphere;
  Mesh coarse_tube, coarse_disk, coarse_sphere;  // a ribbon, a hexagon, a billboard
  Mesh box, closed_cylinder;                     // the obstacles' shapes
  GLuint instance_buffer = 0;
  std::size_t instance_capacity = 0, line_capacity = 0, overlay_capacity = 0;  // bytes of buffer storage
  GLuint line_vao = 0, line_buffer = 0;
  GLuint overlay_vao = 0, overlay_buffer = 0;
  // Final image: colour + depth; the scene's target except with multisampling.
  GLuint final_fbo = 0, final_colour = 0, final_depth = 0;
  // MSAA: the scene goes to multisampled renderbuffers, resolved into the final image.
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;
  std::map<int, std::pair<FontAtlas, GLuint>> fonts;  // by size [px]: atlas and its texture
  int max_texture_px = 2048;                          // GL_MAX_TEXTURE_SIZE (2048: the least GLES 3.0 allows)
  std::vector<GpuInstance> instances;
  std::vector<std::pair<float, std::uint32_t>> far_first;  // translucent shapes by distance, reused
  std::vector<GpuLineVertex> line_vertices;
  std::vector<GpuOverlayVertex> overlay_vertices;
  std::vector<std::uint8_t> rgba;
  std::vector<std::uint8_t> unfiltered;  // the read-back frame before FXAA
  std::vector<std::uint8_t> keep;        // pixels FXAA leaves alone: the overlay's
  int draw_calls = 0;

  Mesh upload(const MeshData& d) {
    Mesh m;
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vertices);
    glBindBuffer(GL_ARRAY_BUFFER, m.vertices);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(d.vertices.size() * sizeof(float)), d.vertices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    glGenBuffers(1, &m.indices);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(d.indices.size() * sizeof(std::uint16_t)), d.indices.data(),
                 GL_STATIC_DRAW);
    m.index_count = static_cast<GLsizei>(d.indices.size());
    // Per-instance attributes from the shared instance buffer.
    glBindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(GpuInstance), reinterpret_cast<void*>(offsetof(GpuInstance, a)));
    glVertexAttribDivisor(2, 1);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, sizeof(GpuInstance), reinterpret_cast<void*>(offsetof(GpuInstance, b)));
    glVertexAttribDivisor(3, 1);
    glEnableVertexAttribArray(4);
    glVertexAttribPointer(4, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GpuInstance),
                          reinterpret_cast<void*>(offsetof(GpuInstance, colour)));
    glVertexAttribDivisor(4, 1);
    glBindVertexArray(0);
    return m;
  }

  const std::pair<FontAtlas, GLuint>& font(int size_px) {
    auto it = fonts.find(size_px);
    if (it != fonts.end()) return it->second;
    FontAtlas atlas = make_font_atlas(size_px, max_texture_px);
    GLuint texture = 0;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas.width, atlas.height, 0, GL_RED, GL_UNSIGNED_BYTE, atlas.coverage.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return fonts.emplace(size_px, std::make_pair(std::move(atlas), texture)).first->second;
  }
};

Renderer::Renderer(const RenderOptions& options) : options_(options), gl_(std::make_unique<Gl>()) {
  const int w = options.width_px, h = options.height_px;
  Gl& g = *gl_;
  const GlLimits limits = gl_limits();
  if (const std::optional<std::string> problem = image_size_problem(w, h, limits)) {
    throw RenderError(fmt::format("an image of {} x {} pixels: {}", w, h, *problem));
  }
  g.max_texture_px = limits.texture_px;
  g.mesh_program = link(kMeshVertex, kMeshFragment, "mesh");
  g.line_program = link(kLineVertex, kFlatFragment, "line");
  g.overlay_program = link(kOverlayVertex, kOverlayFragment, "overlay");
  glGenBuffers(1, &g.instance_buffer);
  g.tube = g.upload(tube_mesh(8));
  g.disk = g.upload(disk_mesh(24));
  g.sphere = g.upload(sphere_mesh());
  g.coarse_tube = g.upload(quad_mesh(true));
  g.coarse_disk = g.upload(disk_mesh(6));
  g.coarse_sphere = g.upload(quad_mesh(false));
  g.box = g.upload(box_mesh());
  g.closed_cylinder = g.upload(closed_cylinder_mesh(kCylinderSides));

  glGenVertexArrays(1, &g.line_vao);
  glBindVertexArray(g.line_vao);
  glGenBuffers(1, &g.line_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, g.line_buffer);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(GpuLineVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GpuLineVertex),
                        reinterpret_cast<void*>(offsetof(GpuLineVertex, colour)));

  glGenVertexArrays(1, &g.overlay_vao);
  glBindVertexArray(g.overlay_vao);
  glGenBuffers(1, &g.overlay_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, g.overlay_buffer);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(GpuOverlayVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(GpuOverlayVertex),
                        reinterpret_cast<void*>(offsetof(GpuOverlayVertex, uv)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GpuOverlayVertex),
                        reinterpret_cast<void*>(offsetof(GpuOverlayVertex, colour)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, sizeof(GpuOverlayVertex),
                        reinterpret_cast<void*>(offsetof(GpuOverlayVertex, textured)));
  glBindVertexArray(0);

  // The final image.
  glGenFramebuffers(1, &g.final_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, g.final_fbo);
  glGenRenderbuffers(1, &g.final_colour);
  glBindRenderbuffer(GL_RENDERBUFFER, g.final_colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g.final_colour);
  glGenRenderbuffers(1, &g.final_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, g.final_depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.final_depth);
  check_framebuffer("final");

  if (options.anti_aliasing == AntiAliasing::Msaa4) {
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const GLsizei samples = std::min<GLint>(4, max_samples);
    glGenFramebuffers(1, &g.msaa_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, g.msaa_fbo);
    glGenRenderbuffers(1, &g.msaa_colour);
    glBindRenderbuffer(GL_RENDERBUFFER, g.msaa_colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g.msaa_colour);
    glGenRenderbuffers(1, &g.msaa_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, g.msaa_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.msaa_depth);
    check_framebuffer("multisampled scene");
  }
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) throw RenderError(fmt::format("OpenGL error 0x{:x} while setting up", e));
}

Renderer::~Renderer() {
  Gl& g = *gl_;
  for (auto& [size, font] : g.fonts) glDeleteTextures(1, &font.second);
  for (Mesh* m : {&g.tube, &g.disk, &g.sphere, &g.coarse_tube, &g.coarse_disk, &g.coarse_sphere, &g.box, &g.closed_cylinder}) {
    glDeleteVertexArrays(1, &m->vao);
    glDeleteBuffers(1, &m->vertices);
    glDeleteBuffers(1, &m->indices);
  }
  const GLuint buffers[] = {g.instance_buffer, g.line_buffer, g.overlay_buffer};
  glDeleteBuffers(3, buffers);
  const GLuint arrays[] = {g.line_vao, g.overlay_vao};
  glDeleteVertexArrays(2, arrays);
  const GLuint framebuffers[] = {g.final_fbo, g.msaa_fbo};
  glDeleteFramebuffers(2, framebuffers);
  const GLuint renderbuffers[] = {g.final_colour, g.final_depth, g.msaa_colour, g.msaa_depth};
  glDeleteRenderbuffers(4, renderbuffers);
  for (GLuint p : {g.mesh_program, g.line_program, g.overlay_program}) glDeleteProgram(p);
}

namespace {

void put_colour(std::uint8_t (&out)[4], const Rgba& c) { std::memcpy(out, c.data(), 4); }

GpuInstance instance_of(const Tube& t) {
  GpuInstance out{{t.a.x(), t.a.y(), t.a.z(), t.radius_m}, {t.b.x(), t.b.y(), t.b.z(), 0.0f}, {}};
  put_colour(out.colour, t.colour);
  return out;
}
GpuInstance instance_of(const Disk& d) {
  GpuInstance out{{d.centre.x(), d.centre.y(), d.centre.z(), d.radius_m},
                  {d.normal.x(), d.normal.y(), d.normal.z(), d.lit ? 0.0f : 1.0f},
                  {}};
  put_colour(out.colour, d.colour);
  return out;
}
GpuInstance instance_of(const Box& x) {
  GpuInstance out{{x.centre.x(), x.centre.y(), x.centre.z(), x.yaw_rad},
                  {x.half_size_m.x(), x.half_size_m.y(), x.half_size_m.z(), 0.0f},
                  {}};
  put_colour(out.colour, x.colour);
  return out;
}
GpuInstance instance_of(const Cylinder& c) {
  GpuInstance out{{c.a.x(), c.a.y(), c.a.z(), c.radius_m}, {c.b.x(), c.b.y(), c.b.z(), 0.0f}, {}};
  put_colour(out.colour, c.colour);
  return out;
}
Eigen::Vector3f centre_of(const Box& x) { return x.centre; }
Eigen::Vector3f centre_of(const Cylinder& c) { return 0.5f * (c.a + c.b); }
GpuInstance instance_of(const Sphere& s) {
  GpuInstance out{{s.centre.x(), s.centre.y(), s.centre.z(), s.radius_m}, {0.0f, 0.0f, 0.0f, 0.0f}, {}};
  put_colour(out.colour, s.colour);
  return out;
}

// Where one batch sits in the frame's instance buffer.
struct Range {
  std::size_t first = 0, count = 0;
};

template <class T>
Range append(std::vector<GpuInstance>& out, const std::vector<T>& batch) {
  const Range r{out.size(), batch.size()};
  for (const T& x : batch) out.push_back(instance_of(x));
  return r;
}

// Translucent shapes farthest from the eye first, so that a nearer one blends over a farther one
// (ties in the order given: the same scene gives the same bytes).
template <class T>
Range append_far_first(std::vector<GpuInstance>& out, const std::vector<T>& batch, const Eigen::Vector3f& eye,
                       std::vector<std::pair<float, std::uint32_t>>& order) {
  order.clear();
  for (std::size_t i = 0; i < batch.size(); ++i)
    order.emplace_back(-(centre_of(batch[i]) - eye).squaredNorm(), static_cast<std::uint32_t>(i));
  std::sort(order.begin(), order.end());
  const Range r{out.size(), batch.size()};
  for (const auto& [key, i] : order) out.push_back(instance_of(batch[i]));
  return r;
}

}  // namespace

// Every buffer of a frame is filled once, before its first draw: on llvmpipe, changing a buffer
// that a queued draw reads makes the driver render everything queued so far first (a whole pass
// over the image, several milliseconds at 1280x720), so per-batch uploads cost a pass each.
void Renderer::draw(const Scene& scene, std::vector<std::uint8_t>& rgb) {
  Gl& g = *gl_;
  g.draw_calls = 0;
  const int w = options_.width_px, h = options_.height_px;

  // 1. Everything the frame draws, into three CPU arrays.
  g.instances.clear();
  const Range shadows = append(g.instances, scene.shadows);
  const Range tubes = append(g.instances, scene.tubes);
  const Range disks = append(g.instances, scene.disks);
  const Range spheres = append(g.instances, scene.spheres);
  const Range glows = append(g.instances, scene.glows);
  const Range boxes = append_far_first(g.instances, scene.boxes, scene.camera.eye, g.far_first);
  const Range cylinders = append_far_first(g.instances, scene.cylinders, scene.camera.eye, g.far_first);

  g.line_vertices.clear();
  if (scene.ground_half_extent_m > 0.0f) {
    const float e = scene.ground_half_extent_m;
    const std::array<std::array<float, 2>, 6> corners = {{{-e, -e}, {e, -e}, {e, e}, {-e, -e}, {e, e}, {-e, e}}};
    for (const auto& c : corners) {
      GpuLineVertex v{{c[0], c[1], 0.0f}, {}};
      put_colour(v.colour, scene.ground);
      g.line_vertices.push_back(v);
    }
  }
  const std::size_t ground_vertices = g.line_vertices.size();
  for (const LineVertex& l : scene.ground_shadows) {
    GpuLineVertex v{{l.p.x(), l.p.y(), l.p.z()}, {}};
    put_colour(v.colour, l.colour);
    g.line_vertices.push_back(v);
  }
  const std::size_t lines_first = g.line_vertices.size();
  for (const LineVertex& l : scene.lines) {
    GpuLineVertex v{{l.p.x(), l.p.y(), l.p.z()}, {}};
    put_colour(v.colour, l.colour);
    g.line_vertices.push_back(v);
  }

  g.overlay_vertices.clear();
  auto quad = [&](float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1, const Rgba& c, float textured) {
    const std::array<std::array<float, 4>, 6> corners = {
        {{x0, y0, u0, v0}, {x1, y0, u1, v0}, {x1, y1, u1, v1}, {x0, y0, u0, v0}, {x1, y1, u1, v1}, {x0, y1, u0, v1}}};
    for (const auto& k : corners) {
      GpuOverlayVertex v{{k[0], k[1]}, {k[2], k[3]}, {}, textured};
      put_colour(v.colour, c);
      g.overlay_vertices.push_back(v);
    }
  };
  // Boxes behind labels first: only the renderer knows how wide the text is.
  for (const Label& l : scene.labels) {
    if (l.box[3] == 0) continue;
    const FontAtlas& atlas = g.font(l.size_px).first;
    int widest = 0, lines = 1, current = 0;
    for (char c : l.text) {
      if (c == '\n') {
        ++lines;
        current = 0;
        continue;
      }
      current += atlas.glyph(c).advance;
      widest = std::max(widest, current);
    }
    const float ascent = 0.8f * static_cast<float>(l.size_px);
    const float x0 = static_cast<float>(l.x_px - l.pad_px), y0 = static_cast<float>(l.y_px) - ascent - static_cast<float>(l.pad_px);
    const float x1 = static_cast<float>(l.x_px + widest + l.pad_px);
    const float y1 = static_cast<float>(l.y_px + (lines - 1) * atlas.line_height_px) + 0.3f * static_cast<float>(l.size_px) +
                     static_cast<float>(l.pad_px);
    quad(x0, y0, x1, y1, 0, 0, 0, 0, l.box, 0.0f);
  }
  for (const Panel& p : scene.panels) {
    quad(static_cast<float>(p.x_px), static_cast<float>(p.y_px), static_cast<float>(p.x_px + p.width_px),
         static_cast<float>(p.y_px + p.height_px), 0, 0, 0, 0, p.colour, 0.0f);
  }
  // Glyphs grouped by font size (one texture each), in the order of the sizes' first use.
  struct TextRun {
    GLuint texture;
    std::size_t first, count;
  };
  std::array<TextRun, 8> runs{};
  std::size_t run_count = 0;
  const std::size_t untextured = g.overlay_vertices.size();
  std::array<int, 8> sizes{};
  for (const Label& l : scene.labels) {
    if (std::find(sizes.begin(), sizes.begin() + static_cast<long>(run_count), l.size_px) != sizes.begin() + static_cast<long>(run_count))
      continue;
    if (run_count == sizes.size()) throw RenderError("a scene may use at most 8 font sizes");
    sizes[run_count++] = l.size_px;
  }
  for (std::size_t i = 0; i < run_count; ++i) {
    const auto& [atlas, texture] = g.font(sizes[i]);
    const std::size_t first = g.overlay_vertices.size();
    for (const Label& l : scene.labels) {
      if (l.size_px != sizes[i]) continue;
      float pen_x = static_cast<float>(l.x_px), pen_y = static_cast<float>(l.y_px);
      for (char c : l.text) {
        if (c == '\n') {
          pen_x = static_cast<float>(l.x_px);
          pen_y += static_cast<float>(atlas.line_height_px);
          continue;
        }
        const Glyph& gl = atlas.glyph(c);
        if (gl.width > 0 && gl.height > 0) {
          const float x0 = pen_x + static_cast<float>(gl.bearing_x), y0 = pen_y - static_cast<float>(gl.bearing_y);
          const float aw = static_cast<float>(atlas.width), ah = static_cast<float>(atlas.height);
          quad(x0, y0, x0 + static_cast<float>(gl.width), y0 + static_cast<float>(gl.height), static_cast<float>(gl.x) / aw,
               static_cast<float>(gl.y) / ah, static_cast<float>(gl.x + gl.width) / aw, static_cast<float>(gl.y + gl.height) / ah,
               l.colour, 1.0f);
        }
        pen_x += static_cast<float>(gl.advance);
      }
    }
    runs[i] = {texture, first, g.overlay_vertices.size() - first};
  }

  // 2. One upload per buffer, before any draw, into storage kept from frame to frame (it grows,
  // by doubling, only when a frame needs more): new storage every frame costs the driver fresh
  // pages to fault in, a tenth of a level-5 frame.
  auto upload = [](GLuint buffer, std::size_t& capacity, const auto& data) {
    const std::size_t bytes = data.size() * sizeof(data[0]);
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    if (bytes > capacity) {
      capacity = std::max<std::size_t>(2 * capacity, bytes);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(capacity), nullptr, GL_DYNAMIC_DRAW);
    }
    if (bytes > 0) glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), data.data());
  };
  upload(g.instance_buffer, g.instance_capacity, g.instances);
  upload(g.line_buffer, g.line_capacity, g.line_vertices);
  upload(g.overlay_buffer, g.overlay_capacity, g.overlay_vertices);

  // 3. The 3-D scene.
  const GLuint scene_target = options_.anti_aliasing == AntiAliasing::Msaa4 ? g.msaa_fbo : g.final_fbo;
  glBindFramebuffer(GL_FRAMEBUFFER, scene_target);
  glViewport(0, 0, w, h);
  const auto& bg = scene.background;
  glClearColor(bg[0] / 255.0f, bg[1] / 255.0f, bg[2] / 255.0f, 1.0f);
  glClearDepthf(1.0f);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  const Eigen::Matrix4f view = view_matrix(scene.camera);
  const Eigen::Matrix4f view_proj = projection_matrix(scene.camera, w, h) * view;
  const Eigen::Vector3f eye = scene.camera.eye;
  // The key light comes from above and behind the camera's right shoulder.
  const Eigen::Vector3f forward = (scene.camera.target - eye).normalized();
  Eigen::Vector3f right = forward.cross(Eigen::Vector3f::UnitZ());
  right = right.norm() > 1e-6f ? right.normalized() : Eigen::Vector3f::UnitX();
  const Eigen::Vector3f light = (-forward + 0.6f * right + 1.2f * Eigen::Vector3f::UnitZ()).normalized();

  auto draw_lines = [&](GLenum mode, std::size_t first, std::size_t count) {
    glUseProgram(g.line_program);
    set_view_proj(g.line_program, view_proj);
    glBindVertexArray(g.line_vao);
    glDrawArrays(mode, static_cast<GLint>(first), static_cast<GLsizei>(count));
    ++g.draw_calls;
  };
  if (ground_vertices > 0) {
    // Pushed back in depth so that grid lines and shadows on it win the depth test.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 2.0f);
    glDisable(GL_BLEND);
    draw_lines(GL_TRIANGLES, 0, ground_vertices);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }

  glUseProgram(g.mesh_program);
  set_view_proj(g.mesh_program, view_proj);
  glUniform3fv(glGetUniformLocation(g.mesh_program, "u_eye"), 1, eye.data());
  glUniform3fv(glGetUniformLocation(g.mesh_program, "u_light"), 1, light.data());
  const Eigen::Vector3f camera_right = view.block<1, 3>(0, 0).transpose(), camera_up = view.block<1, 3>(1, 0).transpose();
  glUniform3fv(glGetUniformLocation(g.mesh_program, "u_right"), 1, camera_right.data());
  glUniform3fv(glGetUniformLocation(g.mesh_program, "u_up"), 1, camera_up.data());
  const GLint kind_at = glGetUniformLocation(g.mesh_program, "u_kind");
  const GLint lit_at = glGetUniformLocation(g.mesh_program, "u_lit");
  // A batch is a range of the instance buffer: the instance attributes point at its first
  // instance (GLES 3.0 has no base-instance draw), then one instanced draw.
  auto draw_batch = [&](const Mesh& mesh, int kind, bool lit, const Range& range) {
    if (range.count == 0) return;
    glUseProgram(g.mesh_program);
    glUniform1i(kind_at, kind);
    glUniform1i(lit_at, lit ? 1 : 0);
    glBindVertexArray(mesh.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.instance_buffer);
    const std::size_t base = range.first * sizeof(GpuInstance);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(GpuInstance), reinterpret_cast<void*>(base + offsetof(GpuInstance, a)));
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, sizeof(GpuInstance), reinterpret_cast<void*>(base + offsetof(GpuInstance, b)));
    glVertexAttribPointer(4, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GpuInstance),
                          reinterpret_cast<void*>(base + offsetof(GpuInstance, colour)));
    glDrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_SHORT, nullptr, static_cast<GLsizei>(range.count));
    ++g.draw_calls;
  };

  // Shadows: translucent, on the ground, no depth writes (they must not hide each other).
  glEnable(GL_BLEND);
  glDepthMask(GL_FALSE);
  const bool coarse = scene.coarse;
  const Mesh& disk = coarse ? g.coarse_disk : g.disk;
  draw_batch(g.disk, 1, false, shadows);  // always round: shadows are large and few (one per module)
  if (lines_first > ground_vertices) draw_lines(GL_TRIANGLES, ground_vertices, lines_first - ground_vertices);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  draw_batch(coarse ? g.coarse_tube : g.tube, coarse ? 3 : 0, true, tubes);
  draw_batch(disk, 1, true, disks);
  draw_batch(coarse ? g.coarse_sphere : g.sphere, coarse ? 4 : 2, true, spheres);

  // Lines (grid, trails, paths) and glows blend over the solids without hiding what is behind them.
  glEnable(GL_BLEND);
  glDepthMask(GL_FALSE);
  if (g.line_vertices.size() > lines_first) draw_lines(GL_LINES, lines_first, g.line_vertices.size() - lines_first);
  draw_batch(g.sphere, 2, false, glows);
  // Obstacles last, still without depth writes: everything behind or inside one is drawn by now
  // and shows through it (what is translucent and in front, a line or a flash, is tinted by it).
  // Their far faces go before their near ones (culling picks them): lit differently, they
  // would otherwise blend in the wrong order wherever the near face was drawn first.
  if (boxes.count + cylinders.count > 0) {
    glEnable(GL_CULL_FACE);
    for (const GLenum culled : {GL_FRONT, GL_BACK}) {
      glCullFace(culled);
      draw_batch(g.box, 5, true, boxes);
      draw_batch(g.closed_cylinder, 0, true, cylinders);
    }
    glDisable(GL_CULL_FACE);
  }
  glDepthMask(GL_TRUE);

  // 4. Multisampling resolves into the final image (FXAA comes after the read-back).
  if (options_.anti_aliasing == AntiAliasing::Msaa4) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, g.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g.final_fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, g.final_fbo);
  }

  // 5. The overlay: panels and text in pixels, sharp (after multisampling; FXAA leaves it alone).
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_BLEND);
  glUseProgram(g.overlay_program);
  glUniform2f(glGetUniformLocation(g.overlay_program, "u_screen"), static_cast<float>(w), static_cast<float>(h));
  glUniform1i(glGetUniformLocation(g.overlay_program, "u_atlas"), 0);
  glBindVertexArray(g.overlay_vao);
  glActiveTexture(GL_TEXTURE0);
  if (untextured > 0) {
    glBindTexture(GL_TEXTURE_2D, run_count > 0 ? runs[0].texture : 0);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(untextured));
    ++g.draw_calls;
  }
  for (std::size_t i = 0; i < run_count; ++i) {
    if (runs[i].count == 0) continue;
    glBindTexture(GL_TEXTURE_2D, runs[i].texture);
    glDrawArrays(GL_TRIANGLES, static_cast<GLint>(runs[i].first), static_cast<GLsizei>(runs[i].count));
    ++g.draw_calls;
  }
  glDisable(GL_BLEND);

  // 6. Read back (GLES guarantees RGBA bytes), flip to rows top first, drop alpha.
  g.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, g.rgba.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) throw RenderError(fmt::format("OpenGL error 0x{:x} while drawing", e));
  const bool filter = options_.anti_aliasing == AntiAliasing::Fxaa;
  std::vector<std::uint8_t>& flipped = filter ? g.unfiltered : rgb;
  flipped.resize(static_cast<std::size_t>(w) * h * 3);
  rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = g.rgba.data() + static_cast<std::size_t>(h - 1 - y) * w * 4;
    std::uint8_t* dst = flipped.data() + static_cast<std::size_t>(y) * w * 3;
    for (int x = 0; x < w; ++x) {
      dst[3 * x + 0] = src[4 * x + 0];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  if (filter) {
    // FXAA everywhere but under the overlay's quads (text stays sharp).
    g.keep.assign(static_cast<std::size_t>(w) * h, 0);
    for (std::size_t v = 0; v + 5 < g.overlay_vertices.size(); v += 6) {
      const auto& a = g.overlay_vertices[v].pixel;
      const auto& c = g.overlay_vertices[v + 2].pixel;
      const int x0 = pixel_index(std::floor(std::min(a[0], c[0])) - 1.0f, w);
      const int x1 = pixel_index(std::ceil(std::max(a[0], c[0])) + 1.0f, w);
      const int y0 = pixel_index(std::floor(std::min(a[1], c[1])) - 1.0f, h);
      const int y1 = pixel_index(std::ceil(std::max(a[1], c[1])) + 1.0f, h);
      for (int y = y0; y < y1; ++y) std::fill_n(g.keep.begin() + static_cast<long>(y) * w + x0, std::max(0, x1 - x0), 1);
    }
    fxaa(g.unfiltered, rgb, w, h, g.keep);
  }
}

int Renderer::last_draw_calls() const { return gl_->draw_calls; }

}  // namespace ftasim::render
