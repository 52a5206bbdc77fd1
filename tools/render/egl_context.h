// An offscreen OpenGL ES 3 context through EGL with no window system: a vendor's EGL device where there is one, Mesa's llvmpipe otherwise.
#pragma once

#include <stdexcept>
#include <string>

namespace ftasim::render {

// The renderer cannot run here (no EGL display, no GLES 3 context, a GL error); one line.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which EGL platform to try. Auto: the device platform's hardware devices first (so that a
// machine with an NVIDIA driver renders on it), then Mesa's surfaceless platform (llvmpipe),
// then the device platform's software device.
enum class EglPlatform { Auto, Device, Surfaceless };

// Owns the EGL display and a GLES 3.0 context made current on the calling thread with no
// surface (EGL_KHR_surfaceless_context): all drawing goes into framebuffer objects.
class EglContext {
 public:
  explicit EglContext(EglPlatform platform = EglPlatform::Auto);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // E.g. "surfaceless, EGL 1.5 Mesa Project, OpenGL ES 3.2 Mesa 22.3.6 (llvmpipe (LLVM 15.0.6, 256 bits))".
  const std::string& description() const { return description_; }
  // The GL_RENDERER string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& renderer() const { return renderer_; }
  int max_samples() const { return max_samples_; }

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string description_;
  std::string renderer_;
  int max_samples_ = 0;
};

}  // namespace ftasim::render
