#pragma once
// The viewer's frames on the GPU: the GPU backend draws into textures of the window's context
// (shared with the render thread's hidden context), which the window shows as they are — no
// readback, no upload. Three, so the thread always has one that is neither on screen nor
// waiting to be shown.

#include <array>

#include "boldray/render/renderer.h"

namespace boldray::viewer {

class GpuFrames {
 public:
  GpuFrames() = default;
  ~GpuFrames();  // with the render thread's context current
  GpuFrames(const GpuFrames&) = delete;
  GpuFrames& operator=(const GpuFrames&) = delete;

  /// Draws with `renderer` (a backend that renders to GPU targets) into a texture other than
  /// `busyA` and `busyB`, waits for the GPU, and returns that texture (RGBA8, opaque, rows
  /// bottom to top as GL stores them).
  unsigned draw(Renderer& renderer, const OrbitCamera& camera, const RenderParams& params,
                int width, int height, unsigned busyA, unsigned busyB);

 private:
  struct Target {
    unsigned texture = 0, framebuffer = 0;
    int width = 0, height = 0;
  };
  std::array<Target, 3> targets_{};
};

}  // namespace boldray::viewer
