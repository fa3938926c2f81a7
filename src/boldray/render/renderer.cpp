#include "boldray/render/renderer.h"

#include <string>

#include "boldray/util/error.h"

namespace boldray {

void Renderer::render(const OrbitCamera&, const RenderParams&, GpuTarget&) {
  throw Error("the " + std::string(name()) + " renderer draws into CPU frames only");
}

}  // namespace boldray
