// An offscreen OpenGL ES 3 context through EGL with no window system (PITFALLS.md: the pbuffer bit, the EXT entry points).
#include "tools/render/egl_context.h"

#include <cstring>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <fmt/format.h>

namespace ftasim::render {
namespace {

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return fmt::format("EGL error 0x{:x}", e);
  }
}

struct Candidate {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
};

// Tries to make a GLES 3 context on one display; returns the context or EGL_NO_CONTEXT and why.
EGLContext make_context(EGLDisplay display, std::string& why) {
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    why = "eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
    return EGL_NO_CONTEXT;
  }
  if (!has_extension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    why = "no EGL_KHR_surfaceless_context";
    eglTerminate(display);
    return EGL_NO_CONTEXT;
  }
  // eglChooseConfig defaults to EGL_WINDOW_BIT, which no surfaceless config has (PITFALLS.md).
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT,
                                      EGL_RED_SIZE,     8,               EGL_GREEN_SIZE,      8,
                                      EGL_BLUE_SIZE,    8,               EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &configs) != EGL_TRUE || configs < 1) {
    why = "no EGL config for OpenGL ES 3 pbuffers";
    eglTerminate(display);
    return EGL_NO_CONTEXT;
  }
  if (eglBindAPI(EGL_OPENGL_ES_API) != EGL_TRUE) {
    why = "eglBindAPI(EGL_OPENGL_ES_API) failed";
    eglTerminate(display);
    return EGL_NO_CONTEXT;
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) {
    why = "eglCreateContext (OpenGL ES 3.0) failed (" + egl_error_name(eglGetError()) + ")";
    eglTerminate(display);
    return EGL_NO_CONTEXT;
  }
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
    why = "eglMakeCurrent without a surface failed (" + egl_error_name(eglGetError()) + ")";
    eglDestroyContext(display, context);
    eglTerminate(display);
    return EGL_NO_CONTEXT;
  }
  return context;
}

}  // namespace

EglContext::EglContext(EglPlatform platform) {
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  // EXT entry points are not exported by libEGL: fetch them (PITFALLS.md).
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string =
      reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (get_platform_display == nullptr) {
    throw RenderError("no EGL display: this EGL has no eglGetPlatformDisplayEXT (install Debian's libegl1 and libegl-mesa0)");
  }

  // Candidates in order of preference.
  std::vector<Candidate> hardware, software, surfaceless;
  if ((platform != EglPlatform::Surfaceless) && query_devices != nullptr &&
      has_extension(client_extensions, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices(16, devices, &count) == EGL_TRUE) {
      for (EGLint i = 0; i < count; ++i) {
        const char* device_extensions =
            query_device_string != nullptr ? query_device_string(devices[i], EGL_EXTENSIONS) : nullptr;
        const bool is_software = has_extension(device_extensions, "EGL_MESA_device_software");
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d == EGL_NO_DISPLAY) continue;
        (is_software ? software : hardware).push_back({d, fmt::format("device {}{}", i, is_software ? " (software)" : "")});
      }
    }
  }
  if (platform != EglPlatform::Device && has_extension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) surfaceless.push_back({d, "surfaceless"});
  }
  std::vector<Candidate> order = hardware;
  order.insert(order.end(), surfaceless.begin(), surfaceless.end());
  order.insert(order.end(), software.begin(), software.end());

  std::string reasons;
  for (const Candidate& c : order) {
    std::string why;
    EGLContext context = make_context(c.display, why);
    if (context == EGL_NO_CONTEXT) {
      reasons += (reasons.empty() ? "" : "; ") + c.platform + ": " + why;
      continue;
    }
    display_ = c.display;
    context_ = context;
    renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples_);
    description_ = fmt::format("{}, EGL {} {}, {} ({})", c.platform, eglQueryString(c.display, EGL_VERSION),
                               eglQueryString(c.display, EGL_VENDOR),
                               reinterpret_cast<const char*>(glGetString(GL_VERSION)), renderer_);
    return;
  }
  if (order.empty()) {
    throw RenderError(
        "no EGL display: neither the device platform nor Mesa's surfaceless platform is available (install Debian's "
        "libegl-mesa0 and libgl1-mesa-dri)");
  }
  throw RenderError("no OpenGL ES 3 context could be made: " + reasons);
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer (make sanitize) the display stays initialised: eglTerminate unloads
  // Mesa's driver, and LeakSanitizer can then no longer name the module of the blocks the driver
  // keeps for the process's life, nor suppress them (tools/sanitize/lsan.supp).
#else
  eglTerminate(display_);
#endif
}

}  // namespace ftasim::render
