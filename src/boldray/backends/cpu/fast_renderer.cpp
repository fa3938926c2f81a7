#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "boldray/backends/cpu/fast_renderer_parts.h"
#include "boldray/backends/cpu/reference_stages.h"

namespace boldray::cpu {
namespace {

/// The maximum intensity projection of the activity over a tile, blended over what the kernel
/// drew there (or the background). Scalar: the functional box is small, and this is the
/// reference's own code, so both renderers agree exactly on it.
void projectActivity(const Scene& scene, const RenderParams& params, const CameraFrame& camera,
                     int x0, int y0, int x1, int y1, Frame& frame) {
  const bool overKernel = params.mode != RenderMode::Functional;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      float* p = frame.pixel(x, y);
      // Undo the background to get back the ray's own associated colour.
      const double transmit = overKernel ? 1.0 - p[3] : 1.0;
      Accumulator acc;
      if (overKernel) {
        acc.r = p[0] - transmit * params.background.r;
        acc.g = p[1] - transmit * params.background.g;
        acc.b = p[2] - transmit * params.background.b;
        acc.alpha = p[3];
      }
      const Ray ray = camera.rayThroughPixel(x + 0.5, y + 0.5);
      blendMaximum(acc, scene.functional, maximumActivity(scene, params, ray));
      const double left = 1.0 - acc.alpha;
      p[0] = static_cast<float>(acc.r + left * params.background.r);
      p[1] = static_cast<float>(acc.g + left * params.background.g);
      p[2] = static_cast<float>(acc.b + left * params.background.b);
      p[3] = static_cast<float>(acc.alpha);
    }
}

}  // namespace

FastRenderer::FastRenderer() : cache_(std::make_unique<Cache>()) {}
FastRenderer::~FastRenderer() = default;

void FastRenderer::setScene(const Scene& scene, SceneChange changes) {
  scene_ = scene;
  pending_ = pending_ | changes;
  cache_->fallback.setScene(scene, changes);
}

void FastRenderer::render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) {
  Cache& c = *cache_;
  const Scene& scene = scene_;
  const bool onlyTimeChanged = pending_ == SceneChange::TimePoint;
  c.invalidate(pending_);
  pending_ = SceneChange::None;
  const bool functionalMode = params.mode == RenderMode::Functional;
  KernelScene k;
  k.mode = params.mode;
  k.anatomyOn = !functionalMode && scene.anatomy.volume;
  // A maximum intensity projection of the activity is a pass of its own, after the kernel.
  const bool projected = scene.functional.projection == Projection::Maximum &&
                         params.mode != RenderMode::Structural && scene.functional.current &&
                         scene.functional.baseline;
  k.functionalOn = params.mode != RenderMode::Structural && scene.functional.current &&
                   scene.functional.baseline && !projected;
  k.clip = &params;
  const Volume* box = functionalMode ? scene.functional.current : scene.anatomy.volume;
  if (!box) return fillBackground(params, frame);
  constexpr std::int64_t kMaxVoxels = std::numeric_limits<std::int32_t>::max();
  if ((k.anatomyOn && anatomyHasColour(scene)) ||
      (k.anatomyOn && scene.anatomy.volume->grid.voxelCount() >= kMaxVoxels) ||
      (k.functionalOn && scene.functional.current->grid.voxelCount() >= kMaxVoxels) ||
      std::any_of(scene.overlays.begin(), scene.overlays.end(), [](const OverlayLayer& o) {
        return o.volume()->grid.voxelCount() >= kMaxVoxels || o.volume()->isBricked();
      })) {
    c.fallback.render(camera, params, frame);
    return;
  }
  const Volume* spacingSource = scene.anatomy.volume ? scene.anatomy.volume : box;
  k.stepMm = params.stepVoxels * spacingSource->grid.minSpacingMm();
  const double stepRatio = params.opacityCorrection ? params.stepVoxels : 1.0;
  k.terminateAt = static_cast<float>(params.terminateAt);
  k.background = params.background;
  k.camera = cameraFrame(camera, frame.width, frame.height);
  k.boxGrid = &box->grid;
  if (k.anatomyOn) {
    prepareAnatomy(c, scene.anatomy, stepRatio, bricked_, k);
    if (!gathersReach(k.anatomy)) return c.fallback.render(camera, params, frame);
  }
  k.anatomy.fillsBox = box == scene.anatomy.volume;
  if (k.functionalOn) prepareFunctional(c, scene.functional, stepRatio, activityPerSample_, k);
  prepareOverlays(c, scene, stepRatio, k);
  if (k.anatomyOn && (k.functionalOn || anyOverlayMap(scene.overlays)))
    k.showThroughMm = static_cast<float>(scene.showThroughMm);
  if (skipping_ && (k.anatomyOn || k.functionalOn)) {
    if (!c.skipMade || c.skipMode != params.mode) prepareSkipping(c, scene, params.mode, k);
    k.skip = c.skip;
    for (int i = 0; i < k.overlayCount; ++i) {  // each map's own cells, made with the mask
      const Cache::OverlayTables& t = c.overlayTables[static_cast<std::size_t>(i)];
      KernelOverlay& o = k.overlays[static_cast<std::size_t>(i)];
      if (!o.lut || t.cellShows.empty()) continue;
      o.cellShows = t.cellShows.data();
      for (int a = 0; a < 3; ++a) o.cellDims[a] = t.cellDims[a];
      o.inverseCellVoxels = 1.0f / static_cast<float>(t.cellVoxels);
    }
  }

  k.setRays();
  k.ceiling = ceiling_;
  std::atomic<std::int64_t> samples{0};
  k.sampleCounter = &samples;
  const bool kernelDraws = k.anatomyOn || k.functionalOn || k.overlayCount > 0;
  // Only the time point changed, the view did not: cast only the tiles activity can reach.
  std::vector<CellBox> castTiles;
  if (incremental_ && onlyTimeChanged && c.lastValid && k.functionalOn && k.skip.visible &&
      frame.width == c.lastWidth && frame.height == c.lastHeight && camera == c.lastCamera &&
      params == c.lastParams && c.lastVisible.size() == c.visible.size()) {
    castTiles = tilesMeetingActivity(c.lastVisible, c.visible, k.skip, functionalMode, *k.boxGrid,
                                     k.camera);
  }
  // What the next frame needs to draw only what changed, kept while playing (a copy of the
  // frame costs ~1 ms, which a turning camera should not pay): the first frame of a playback
  // is cast whole, the next ones incrementally. Each tile copies its own pixels, in or out.
  const bool keep = onlyTimeChanged && kernelDraws && !projected && skipping_ && !ceiling_;
  if (keep) c.lastRgba.resize(frame.rgba.size());
  // Tiles no visible cell projects to take no samples: the background, without ray setup.
  std::vector<CellBox> reached;
  if (kernelDraws && k.skip.visible && !projected && !k.ceiling)
    reached = tilesReached(c.visibleBoxes, k.skip, *k.boxGrid, k.camera);
  const int tilesX = (frame.width + kTileSize - 1) / kTileSize;
  const int tilesY = (frame.height + kTileSize - 1) / kTileSize;
  std::atomic<std::int64_t> cast{0};
  parallel::forEach(0, tilesX * tilesY, [&](int t) {
    const int x0 = t % tilesX * kTileSize, y0 = t / tilesX * kTileSize;
    const int x1 = std::min(x0 + kTileSize, frame.width),
              y1 = std::min(y0 + kTileSize, frame.height);
    if (!castTiles.empty() && !holdsCells(castTiles[static_cast<std::size_t>(t)]))
      return copyTile(c.lastRgba, frame.rgba, frame.width, x0, y0, x1, y1);  // the last frame's
    const CellBox* reach = reached.empty() ? nullptr : &reached[static_cast<std::size_t>(t)];
    if (reach && !holdsCells(*reach)) {
      fillBackground(params, frame, x0, y0, x1, y1);
    } else {
      if (kernelDraws) renderTile(k, x0, y0, x1, y1, frame, reach);
      if (projected) projectActivity(scene, params, k.camera, x0, y0, x1, y1, frame);
      cast.fetch_add(1, std::memory_order_relaxed);
    }
    if (keep) copyTile(frame.rgba, c.lastRgba, frame.width, x0, y0, x1, y1);
  });
  lastSamples_ = samples.load();
  lastTilesCast_ = cast.load();
  c.lastValid = keep;
  if (c.lastValid) {
    c.lastVisible = c.visible;
    c.lastCamera = camera;
    c.lastParams = params;
    c.lastWidth = frame.width;
    c.lastHeight = frame.height;
  }
}

const char* FastRenderer::simdTarget() {
  return simdTargetName();
}

}  // namespace boldray::cpu
