#pragma once
// Backends by name (ChameleonRT's render_plugin): the one place that knows which renderers
// exist. Adding a backend is one entry in backends.cpp.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "boldray/render/renderer.h"

namespace boldray::engine {

/// The registered backend names, in the order they are offered ("fast" first: the default).
std::vector<std::string> rendererNames();

/// Throws Error naming the known backends unless `name` is one of them.
void checkRendererName(const std::string& name);

/// A new backend registered as `name`. Throws Error naming the known backends for an unknown
/// name. A backend belongs to the thread that uses it: make it on that thread when its context
/// is per thread (GL).
std::unique_ptr<Renderer> makeRenderer(const std::string& name);

}  // namespace boldray::engine
