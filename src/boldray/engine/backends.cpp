#include "boldray/engine/backends.h"

#include <utility>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/gl/gl_renderer.h"
#include "boldray/util/error.h"

namespace boldray::engine {
namespace {

using Factory = std::unique_ptr<Renderer> (*)();

const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> backends = {
      {"fast", [] { return std::unique_ptr<Renderer>(std::make_unique<cpu::FastRenderer>()); }},
      {"reference",
       [] { return std::unique_ptr<Renderer>(std::make_unique<cpu::ReferenceRenderer>()); }},
      {"gpu", [] { return std::unique_ptr<Renderer>(gl::GlRenderer::makeHeadless()); }},
  };
  return backends;
}

}  // namespace

std::vector<std::string> rendererNames() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

void checkRendererName(const std::string& name) {
  std::string known;
  for (const auto& entry : registry()) {
    if (entry.first == name) return;
    known += (known.empty() ? "" : ", ") + entry.first;
  }
  throw Error("--renderer: unknown backend '" + name + "' (known: " + known + ")");
}

std::unique_ptr<Renderer> makeRenderer(const std::string& name) {
  checkRendererName(name);
  for (const auto& [n, make] : registry())
    if (n == name) return make();
  return nullptr;  // not reached: checked above
}

}  // namespace boldray::engine
