#include "boldray/backends/gl/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <array>
#include <vector>

#include "boldray/backends/gl/gl_api.h"
#include "boldray/util/error.h"

namespace boldray::gl {
namespace {

template <typename F>
F eglFunction(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

std::string eglErrorText() {
  const EGLint code = eglGetError();
  switch (code) {
    case EGL_SUCCESS:
      return "no EGL driver answered";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH (no OpenGL 4.5 core profile)";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    default:
      return "EGL error " + std::to_string(code);
  }
}

/// Initializes a display of `platform`; EGL_NO_DISPLAY when it does not work here.
EGLDisplay initialize(EGLenum platform, void* nativeDisplay) {
  const auto getPlatformDisplay =
      eglFunction<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!getPlatformDisplay) return EGL_NO_DISPLAY;
  EGLDisplay display = getPlatformDisplay(platform, nativeDisplay, nullptr);
  if (display == EGL_NO_DISPLAY) return EGL_NO_DISPLAY;
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return EGL_NO_DISPLAY;
  return display;
}

/// True for Mesa's software device (llvmpipe), which says so in its extensions.
bool isSoftwareDevice(EGLDeviceEXT device) {
  const auto queryString = eglFunction<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  const char* extensions = queryString ? queryString(device, EGL_EXTENSIONS) : nullptr;
  return extensions &&
         std::string(extensions).find("EGL_MESA_device_software") != std::string::npos;
}

/// The EGL devices of this machine, hardware first (NVIDIA's driver lists its GPUs here; Mesa
/// adds a software device).
std::vector<EGLDeviceEXT> devices() {
  const auto queryDevices = eglFunction<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  if (!queryDevices) return {};
  std::array<EGLDeviceEXT, 16> found{};
  EGLint count = 0;
  if (!queryDevices(static_cast<EGLint>(found.size()), found.data(), &count)) return {};
  std::vector<EGLDeviceEXT> list(found.begin(), found.begin() + count);
  std::stable_partition(list.begin(), list.end(),
                        [](EGLDeviceEXT d) { return !isSoftwareDevice(d); });
  return list;
}

EGLContext createCoreContext(EGLDisplay display) {
  if (!eglBindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  // No config and no surface (EGL_KHR_no_config_context, EGL_KHR_surfaceless_context): the
  // backend renders into framebuffers of its own.
  return eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
}

}  // namespace

bool GlInfo::isSoftware() const {
  for (const char* name : {"llvmpipe", "softpipe", "SwiftShader", "Software Rasterizer"})
    if (renderer.find(name) != std::string::npos) return true;
  return false;
}

std::unique_ptr<HeadlessContext> HeadlessContext::make() {
  std::unique_ptr<HeadlessContext> made(new HeadlessContext);
  std::string tried;
  // A hardware device first (EGL's device platform: NVIDIA with no X), then Mesa's surfaceless.
  for (EGLDeviceEXT device : devices()) {
    EGLDisplay display = initialize(EGL_PLATFORM_DEVICE_EXT, device);
    if (display == EGL_NO_DISPLAY) continue;
    if (EGLContext context = createCoreContext(display); context != EGL_NO_CONTEXT) {
      made->display_ = display;
      made->context_ = context;
      made->platform_ = "device";
      return made;
    }
    tried += " device: " + eglErrorText() + ";";
  }
  EGLDisplay display = initialize(EGL_PLATFORM_SURFACELESS_MESA, nullptr);
  if (display == EGL_NO_DISPLAY)
    throw Error("--renderer gpu: no OpenGL context can be made here:" + tried +
                " EGL's surfaceless platform is not available (" + eglErrorText() +
                "; Debian: libegl1 libegl-mesa0 libgl1-mesa-dri)");
  EGLContext context = createCoreContext(display);
  if (context == EGL_NO_CONTEXT)
    throw Error("--renderer gpu: no OpenGL 4.5 core context can be made here:" + tried +
                " surfaceless: " + eglErrorText());
  made->display_ = display;
  made->context_ = context;
  made->platform_ = "surfaceless";
  return made;
}

HeadlessContext::~HeadlessContext() {
  if (context_) eglDestroyContext(static_cast<EGLDisplay>(display_), context_);
}

ContextScope::ContextScope(const HeadlessContext* context) : context_(context) {
  if (!context_) return;
  previousDisplay_ = eglGetCurrentDisplay();
  previousDraw_ = eglGetCurrentSurface(EGL_DRAW);
  previousRead_ = eglGetCurrentSurface(EGL_READ);
  previousContext_ = eglGetCurrentContext();
  if (previousContext_ == context_->context_) return;
  eglBindAPI(EGL_OPENGL_API);
  if (!eglMakeCurrent(static_cast<EGLDisplay>(context_->display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                      context_->context_))
    throw Error("--renderer gpu: the OpenGL context cannot be made current on this thread (" +
                eglErrorText() + ")");
}

ContextScope::~ContextScope() {
  if (!context_ || previousContext_ == context_->context_) return;
  if (previousContext_)
    eglMakeCurrent(static_cast<EGLDisplay>(previousDisplay_), previousDraw_, previousRead_,
                   previousContext_);
  else
    eglMakeCurrent(static_cast<EGLDisplay>(context_->display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                   EGL_NO_CONTEXT);
}

GlInfo currentGlInfo() {
  auto text = [](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return std::string(s ? s : "?");
  };
  return {text(GL_VENDOR), text(GL_RENDERER), text(GL_VERSION)};
}

std::string whyNoHardwareGpu() {
  const std::vector<EGLDeviceEXT> list = devices();
  if (list.empty()) return "no GPU here (EGL lists no device)";
  if (isSoftwareDevice(list.front()))
    return "no GPU here (EGL lists only Mesa's software rasterizer)";
  return {};
}

GlInfo headlessGlInfo() {
  const auto context = HeadlessContext::make();
  const ContextScope scope(context.get());
  return currentGlInfo();
}

}  // namespace boldray::gl
