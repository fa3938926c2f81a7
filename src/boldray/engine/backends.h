#pragma once
// Backends by name (ChameleonRT's render_plugin): the one place that knows which renderers
// exist. Adding a backend is one entry in backends.cpp.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "boldray/render/renderer.h"

namespace boldray::engine {

/// The names a front end offers: "auto" (the default) and then the registered backends.
std::vector<std::string> rendererNames();

/// Throws Error naming the known backends unless `name` is "auto" or one of them.
void checkRendererName(const std::string& name);

/// What "auto" stands for on this machine, decided once per process: "gpu" where EGL lists a
/// hardware device and a GPU context can be made on it, else "fast", with `notice` saying why
/// (for the user, once).
struct AutoRenderer {
  std::string name;
  std::string notice;  ///< empty when the GPU is used
};
const AutoRenderer& autoRenderer();
/// `name`, with "auto" replaced by what it stands for here.
std::string resolveRendererName(const std::string& name);

/// Where a GPU backend draws: a headless context of its own (EGL), or the context current on the
/// calling thread (the viewer's window, the web page's WebGL2 canvas), which every later call
/// of that backend must then come with. CPU backends ignore it.
enum class RendererContext { Headless, Current };

/// A new backend registered as `name` ("auto": see autoRenderer). Throws Error naming the known
/// backends for an unknown name. A backend belongs to the thread that uses it: make it on that
/// thread when its context is per thread (GL).
std::unique_ptr<Renderer> makeRenderer(const std::string& name);
/// The same with a view's backend settings applied (the GPU's resident memory budget), a GPU
/// backend in `context`.
std::unique_ptr<Renderer> makeRenderer(const std::string& name, double gpuMemoryMb,
                                       RendererContext context = RendererContext::Headless);

}  // namespace boldray::engine
