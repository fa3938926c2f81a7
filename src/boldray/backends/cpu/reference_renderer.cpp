#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/util/parallel.h"

#include "boldray/backends/cpu/reference_stages.h"

namespace boldray::cpu {

void ReferenceRenderer::render(const OrbitCamera& camera, const RenderParams& params,
                               Frame& frame) {
  const Scene& scene = scene_;
  const CameraFrame view = cameraFrame(camera, frame.width, frame.height);
  parallel::forRanges(0, frame.height, 1, [&](int firstRow, int endRow) {
    for (int y = firstRow; y != endRow; ++y)
      for (int x = 0; x < frame.width; ++x) {
        const Ray ray = view.rayThroughPixel(x + 0.5, y + 0.5);
        const Accumulator acc = castRay(scene, params, ray);
        const double transmit = 1.0 - acc.alpha;
        float* px = frame.pixel(x, y);
        px[0] = static_cast<float>(acc.r + transmit * params.background.r);
        px[1] = static_cast<float>(acc.g + transmit * params.background.g);
        px[2] = static_cast<float>(acc.b + transmit * params.background.b);
        px[3] = static_cast<float>(acc.alpha);
      }
  });
}

}  // namespace boldray::cpu
