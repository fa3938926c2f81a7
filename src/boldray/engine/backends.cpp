#include "boldray/engine/backends.h"

#include <utility>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#ifdef BOLDRAY_HAS_GL
#include "boldray/backends/gl/gl_context.h"
#include "boldray/backends/gl/gl_renderer.h"
#endif
#include "boldray/util/error.h"

namespace boldray::engine {
namespace {

using Factory = std::unique_ptr<Renderer> (*)(RendererContext);

const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> backends = {
      {"fast",
       [](RendererContext) {
         return std::unique_ptr<Renderer>(std::make_unique<cpu::FastRenderer>());
       }},
      {"reference",
       [](RendererContext) {
         return std::unique_ptr<Renderer>(std::make_unique<cpu::ReferenceRenderer>());
       }},
#ifdef BOLDRAY_HAS_GL
      {"gpu",
       [](RendererContext context) {
         if (context == RendererContext::Current)
           return std::unique_ptr<Renderer>(gl::GlRenderer::inCurrentContext());
#ifdef BOLDRAY_HAS_HEADLESS_GL
         return std::unique_ptr<Renderer>(gl::GlRenderer::makeHeadless());
#else
         throw Error(
             "--renderer gpu: this build draws on the GPU only in a context of its "
             "caller's (the web page's WebGL2 canvas)");
#endif
       }},
#endif
  };
  return backends;
}

}  // namespace

const AutoRenderer& autoRenderer() {
  static const AutoRenderer chosen = [] {
#ifndef BOLDRAY_HAS_HEADLESS_GL
    return AutoRenderer{"fast",
                        "this build has no GPU backend: rendering with the fast CPU renderer"};
#else
    // Listing EGL's devices is cheap; a context (which loads the driver) is made only where a
    // hardware device is listed, so a machine without a GPU pays nothing for asking.
    std::string why = gl::whyNoHardwareGpu();
    if (why.empty()) {
      try {
        const gl::GlInfo info = gl::headlessGlInfo();
        if (!info.isSoftware()) return AutoRenderer{"gpu", ""};
        why = "no GPU here (OpenGL renders in software: " + info.renderer + ")";
      } catch (const Error& e) {
        why = e.what();
      }
    }
    return AutoRenderer{"fast", why + ": rendering with the fast CPU renderer"};
#endif
  }();
  return chosen;
}

std::string resolveRendererName(const std::string& name) {
  return name == "auto" ? autoRenderer().name : name;
}

std::vector<std::string> rendererNames() {
  std::vector<std::string> names{"auto"};
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

void checkRendererName(const std::string& name) {
  if (name == "auto") return;
  std::string known = "auto";
  for (const auto& entry : registry()) {
    if (entry.first == name) return;
    known += ", " + entry.first;
  }
  throw Error("--renderer: unknown backend '" + name + "' (known: " + known + ")");
}

namespace {

std::unique_ptr<Renderer> makeBackend(const std::string& name, RendererContext context) {
  checkRendererName(name);
  const std::string resolved = resolveRendererName(name);
  for (const auto& [n, make] : registry())
    if (n == resolved) return make(context);
  return nullptr;  // not reached: checked above
}

}  // namespace

std::unique_ptr<Renderer> makeRenderer(const std::string& name) {
  return makeBackend(name, RendererContext::Headless);
}

std::unique_ptr<Renderer> makeRenderer(const std::string& name, double gpuMemoryMb,
                                       RendererContext context) {
  if (!(gpuMemoryMb >= 0)) throw Error("--gpu-memory: must be 0 or more MB");
  std::unique_ptr<Renderer> renderer = makeBackend(name, context);
#ifdef BOLDRAY_HAS_GL
  if (auto* gpu = dynamic_cast<gl::GlRenderer*>(renderer.get()))
    gpu->setResidentBudgetBytes(static_cast<std::int64_t>(gpuMemoryMb * 1e6));
#endif
  return renderer;
}

}  // namespace boldray::engine
