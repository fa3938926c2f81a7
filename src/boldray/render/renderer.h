#pragma once
// The backend interface (ChameleonRT's RenderBackend): CPU reference, CPU fast and a later GPU
// renderer implement these calls; apps choose one.

#include <memory>
#include <string_view>

#include "boldray/render/camera.h"
#include "boldray/render/frame.h"
#include "boldray/render/scene.h"

namespace boldray {

class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Short name for logs and benchmarks ("reference", "fast", …).
  virtual std::string_view name() const = 0;
  /// Renders `scene` seen by `camera` into `frame` (its size chosen by the caller).
  virtual void render(const Scene& scene, const OrbitCamera& camera, const RenderParams& params,
                      Frame& frame) = 0;
};

}  // namespace boldray
