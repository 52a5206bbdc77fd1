// Draws a Scene offscreen with OpenGL ES 3 (instanced batches, FXAA or multisampling) and reads the pixels back.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tools/render/scene.h"

namespace ftasim::render {

// Anti-aliasing. Fxaa: the post-process of fxaa.h on the read-back frame, the overlay left
// sharp (a few ms at 1280x720); Msaa4: four samples per pixel resolved by a blit (about 20 ms
// of clear and resolve per 1280x720 frame on llvmpipe, PITFALLS.md); None.
enum class AntiAliasing { None, Fxaa, Msaa4 };
AntiAliasing anti_aliasing_of(const std::string& name);  // "fxaa", "msaa", "none"; throws std::invalid_argument

struct RenderOptions {
  int width_px = 1280;
  int height_px = 720;
  AntiAliasing anti_aliasing = AntiAliasing::Fxaa;
};

// What the current GL context can draw into and sample from (each the GL's own query).
struct GlLimits {
  int renderbuffer_px = 0;                     // GL_MAX_RENDERBUFFER_SIZE: the image's colour and depth
  int viewport_width_px = 0, viewport_height_px = 0;  // GL_MAX_VIEWPORT_DIMS
  int texture_px = 0;                          // GL_MAX_TEXTURE_SIZE: the overlay's font texture
};
GlLimits gl_limits();  // needs a current context (EglContext)

// Why an image of width x height cannot be drawn with these limits, in words that follow
// "--width W --height H: ", or nothing when it can (llvmpipe: 16384 each way; NVIDIA: 32768).
std::optional<std::string> image_size_problem(int width_px, int height_px, const GlLimits& limits);

// Needs a current GLES 3 context (EglContext) for its whole life. Owns the GL objects; draw()
// allocates nothing once the instance buffers have grown to the largest scene.
class Renderer {
 public:
  explicit Renderer(const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the scene and reads it back as RGB8, rows top first, into rgb (width x height x 3).
  void draw(const Scene& scene, std::vector<std::uint8_t>& rgb);

  const RenderOptions& options() const { return options_; }
  // Draw calls of the last draw(): a handful, whatever the scene's size (every batch is instanced).
  int last_draw_calls() const;

 private:
  struct Gl;
  RenderOptions options_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace ftasim::render
