#include "boldray/render/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace boldray {

std::string_view renderModeName(RenderMode mode) {
  switch (mode) {
    case RenderMode::Structural:
      return "structural";
    case RenderMode::Functional:
      return "functional";
    case RenderMode::Combined:
      return "combined";
  }
  return "?";
}

ActivityColour classifyActivity(const FunctionalLayer& layer, double activity,
                                double opacityValue) {
  if (!activityShows(layer, activity)) return {};
  const bool negative = layer.negativeColormap && activity < 0;
  const double m = std::min(1.0, std::abs(activity) / layer.maxMagnitude);
  const double fade =
      thresholdFade(m * layer.maxMagnitude, thresholdFor(layer, activity), layer.thresholdFloor);
  const double weight = layer.opacityMap ? opacityRamp(layer, opacityValue) : m;
  return {layer.opacityScale * weight * fade,
          (negative ? layer.negativeColormap : layer.colormap)->lookup(m)};
}

std::string_view layerBlendName(LayerBlend blend) {
  switch (blend) {
    case LayerBlend::Over:
      return "over";
    case LayerBlend::Add:
      return "add";
    case LayerBlend::Max:
      return "max";
  }
  return "?";
}

int labelIndexAt(const Volume& labels, Vec3 posVoxel) {
  std::int64_t index = 0;
  for (int a = 2; a >= 0; --a) {
    const double nearest = std::floor(posVoxel[a] + 0.5);
    if (!(nearest >= 0 && nearest < static_cast<double>(labels.grid.dims[a]))) return 0;
    index = index * labels.grid.dims[a] + static_cast<std::int64_t>(nearest);
  }
  return static_cast<int>(labels.voxels[static_cast<std::size_t>(index)]);
}

ActivityColour classifyOverlay(const OverlayLayer& layer, Vec3 posWorld) {
  const Volume& v = *layer.volume();
  const Vec3 posVoxel = v.grid.voxelFromWorld.transformPoint(posWorld);
  if (layer.labels) {
    const int index = labelIndexAt(v, posVoxel);
    if (index <= 0) return {};
    return {layer.labelOpacity, (*layer.labelColours)[static_cast<std::size_t>(index)]};
  }
  double value = 0;
  if (!sampleTrilinear(v, posVoxel, value) || value == 0) return {};
  return classifyActivity(layer.map, value);
}

bool overlayMapShows(const OverlayLayer& layer, Vec3 posWorld) {
  if (layer.labels || !(layer.map.opacityScale > 0)) return false;
  const Volume& v = *layer.volume();
  double value = 0;
  return sampleTrilinear(v, v.grid.voxelFromWorld.transformPoint(posWorld), value) &&
         activityShows(layer.map, value);
}

bool anyOverlayMap(const std::vector<OverlayLayer>& overlays) {
  return std::any_of(overlays.begin(), overlays.end(), [](const OverlayLayer& layer) {
    return !layer.labels && layer.map.opacityScale > 0;
  });
}

void showSigns(FunctionalLayer& layer, bool positive, bool negative) {
  if (!positive) layer.threshold = std::numeric_limits<double>::infinity();
  if (!negative) layer.negativeThreshold = std::numeric_limits<double>::infinity();
}

}  // namespace boldray

namespace boldray {

SampleWindow clipSamples(const RenderParams& params, const Ray& ray, double tFirstMm,
                         double stepMm) {
  SampleWindow w;
  if (params.clipPlanes.empty()) return w;
  // Along the ray each plane's signed distance is linear in k: s(k) = A + B·k, and the convex
  // set — where every plane keeps (s ≤ 0), or for a cutaway where every plane removes (s > 0) —
  // is one interval of k.
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  const auto toIndex = [](double k) {
    return static_cast<std::int64_t>(std::clamp(k, -9.0e15, 9.0e15));
  };
  w.keepInside = !params.cutaway;
  for (const ClipPlane& p : params.clipPlanes) {
    const double b = dot(p.normalWorld, ray.directionWorld) * stepMm;
    const double a =
        dot(p.normalWorld, ray.originWorld + ray.directionWorld * tFirstMm) - p.offsetMm;
    const double root = b != 0 ? -a / b : 0;
    if (!params.cutaway) {  // keep s ≤ 0
      if (b > 0)
        w.last = std::min(w.last, toIndex(std::floor(root)));
      else if (b < 0)
        w.first = std::max(w.first, toIndex(std::ceil(root)));
      else if (a > 0)
        w.first = kMax, w.last = kMin;  // parallel, on the removed side
    } else {                            // remove s > 0
      if (b > 0)
        w.first = std::max(w.first, toIndex(std::floor(root)) + 1);
      else if (b < 0)
        w.last = std::min(w.last, toIndex(std::ceil(root)) - 1);
      else if (a <= 0)
        w.first = kMax, w.last = kMin;  // parallel, on the kept side: cuts nothing
    }
  }
  return w;
}

}  // namespace boldray
