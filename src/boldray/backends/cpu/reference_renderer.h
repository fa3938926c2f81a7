#pragma once
// Reference CPU ray caster — the correctness oracle.
//
// Supports: structural, functional and combined modes; any world alignment of the two volumes;
// step size and opacity correction; early ray termination; background colour.
// Does not do: SIMD, empty-space skipping, bricking (see the fast renderer). Threads over rows
// with oneTBB; each pixel is computed independently, so the image does not depend on threads.
// State: none but the scene it was told.

#include "boldray/render/renderer.h"

namespace boldray::cpu {

class ReferenceRenderer final : public Renderer {
 public:
  std::string_view name() const override { return "reference"; }
  /// Keeps a copy of the scene: the reference prepares nothing.
  void setScene(const Scene& scene, SceneChange) override { scene_ = scene; }
  void render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) override;

 private:
  Scene scene_;
};

}  // namespace boldray::cpu
