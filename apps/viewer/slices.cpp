#include "slices.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace boldray::viewer {
namespace {

struct Bounds {
  Vec3 lo, hi;
};

Bounds worldBounds(const Grid& g) {
  Bounds b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  for (const Vec3& c : g.cornersWorld())
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], c[a]);
      b.hi[a] = std::max(b.hi[a], c[a]);
    }
  return b;
}

/// World axis (0 = x, 1 = y, 2 = z) and sign along the slice's screen-right and screen-down.
struct AxisPair {
  int u, v;
  double uSign, vSign;
};

AxisPair screenAxes(SliceAxis axis, bool radiological) {
  const double lr = radiological ? -1 : 1;
  switch (axis) {
    case SliceAxis::Axial:
      return {0, 1, lr, -1};  // right = R (neurological), down = posterior
    case SliceAxis::Coronal:
      return {0, 2, lr, -1};  // down = inferior
    case SliceAxis::Sagittal:
      return {1, 2, -1, -1};  // right = posterior: anterior on the left
  }
  return {0, 1, 1, -1};
}

char letter(int axis, double sign) {
  static constexpr char kPositive[] = {'R', 'A', 'S'}, kNegative[] = {'L', 'P', 'I'};
  return sign > 0 ? kPositive[axis] : kNegative[axis];
}

/// `colour` on the pixels of `inside` with a 4-neighbour outside it (NiiVue's outlines, in 2D).
void outlineRegions(const std::vector<std::uint8_t>& inside, int width, int height,
                    std::vector<std::uint8_t>& rgba, std::array<std::uint8_t, 3> colour) {
  const auto at = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < width && y < height &&
           inside[static_cast<std::size_t>(y) * width + x];
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (at(x, y) && !(at(x - 1, y) && at(x + 1, y) && at(x, y - 1) && at(x, y + 1)))
        for (int ch = 0; ch < 3; ++ch)
          rgba[(static_cast<std::size_t>(y) * width + x) * 4 + ch] = colour[std::size_t(ch)];
}

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
}

}  // namespace

SlicePlane slicePlane(const Grid& anatomy, SliceAxis axis, Vec3 crosshairWorld, bool radiological,
                      int maxPixels) {
  const Bounds b = worldBounds(anatomy);
  const AxisPair ax = screenAxes(axis, radiological);
  const double extentU = b.hi[ax.u] - b.lo[ax.u], extentV = b.hi[ax.v] - b.lo[ax.v];
  const double pixelMm =
      std::max(anatomy.minSpacingMm(), std::max(extentU, extentV) / std::max(maxPixels, 1));
  SlicePlane p;
  p.axis = axis;
  p.width = std::max(1, static_cast<int>(std::ceil(extentU / pixelMm)));
  p.height = std::max(1, static_cast<int>(std::ceil(extentV / pixelMm)));
  p.uWorld[ax.u] = ax.uSign * pixelMm;
  p.vWorld[ax.v] = ax.vSign * pixelMm;
  p.originWorld = crosshairWorld;
  // Pixel centres start half a pixel inside the box edge that the screen axis starts from.
  p.originWorld[ax.u] = (ax.uSign > 0 ? b.lo[ax.u] : b.hi[ax.u]) + 0.5 * ax.uSign * pixelMm;
  p.originWorld[ax.v] = (ax.vSign > 0 ? b.lo[ax.v] : b.hi[ax.v]) + 0.5 * ax.vSign * pixelMm;
  return p;
}

Vec3 worldAtPixel(const SlicePlane& p, double px, double py) {
  return p.originWorld + p.uWorld * px + p.vWorld * py;
}

std::array<double, 2> pixelOfWorld(const SlicePlane& p, Vec3 world) {
  const Vec3 d = world - p.originWorld;
  return {dot(d, p.uWorld) / dot(p.uWorld, p.uWorld), dot(d, p.vWorld) / dot(p.vWorld, p.vWorld)};
}

std::array<char, 4> edgeLetters(const SlicePlane& p) {
  auto axisOf = [](Vec3 v) { return std::abs(v.x) > 0 ? 0 : (std::abs(v.y) > 0 ? 1 : 2); };
  const int u = axisOf(p.uWorld), v = axisOf(p.vWorld);
  const double su = p.uWorld[u], sv = p.vWorld[v];
  return {letter(u, -su), letter(u, su), letter(v, -sv), letter(v, sv)};
}

SliceLayers sliceLayers(const Session& session, const ViewSettings& s,
                        const std::vector<Colormap>& colormaps, const SlicePlane& plane) {
  const Volume& anatomy = session.data().anatomy;
  const Colormap& map = colormaps[static_cast<std::size_t>(s.anatomyColormap)];
  SliceLayers layers;
  layers.plane = plane;
  const auto pixels = static_cast<std::size_t>(plane.width) * plane.height;
  layers.anatomyRgba.assign(pixels * 4, 0);
  layers.functionalIndex.assign(pixels, -1);
  for (int py = 0; py < plane.height; ++py)
    for (int px = 0; px < plane.width; ++px) {
      const Vec3 world = worldAtPixel(plane, px, py);
      const std::size_t i = static_cast<std::size_t>(py) * plane.width + px;
      double value = 0;
      Rgb c{0, 0, 0};
      if (sampleTrilinear(anatomy, anatomy.grid.voxelFromWorld.transformPoint(world), value) &&
          std::isfinite(value))
        c = map.lookup(s.window.normalize(value));
      std::uint8_t* out = &layers.anatomyRgba[i * 4];
      out[0] = toByte(c.r), out[1] = toByte(c.g), out[2] = toByte(c.b), out[3] = 255;
      if (session.hasFunctional())
        if (const auto voxel = nearestVoxel(session.data().functional->grid(), world))
          layers.functionalIndex[i] = voxel->second;
    }
  return layers;
}

std::vector<std::uint8_t> compositeSlice(const SliceLayers& layers, const Session& session,
                                         const ViewSettings& s,
                                         const std::vector<Colormap>& colormaps,
                                         const SliceHighlight& highlight,
                                         const std::vector<OverlayLayer>& overlays) {
  std::vector<std::uint8_t> rgba = layers.anatomyRgba;
  const int w = layers.plane.width, h = layers.plane.height;
  // The layers over whatever is below, each pixel at its world point.
  const auto drawOverlays = [&] {
    if (overlays.empty()) return;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Vec3 world = worldAtPixel(layers.plane, x, y);
        std::uint8_t* out = &rgba[(static_cast<std::size_t>(y) * w + x) * 4];
        for (const OverlayLayer& layer : overlays) {
          const ActivityColour c = classifyOverlay(layer, world);
          if (c.alpha <= 0) continue;
          const double weight = layer.labels ? std::min(1.0, layer.labelOpacity) : 1.0;
          const double colour[3] = {c.colour.r, c.colour.g, c.colour.b};
          for (int ch = 0; ch < 3; ++ch)
            out[ch] = toByte((1 - weight) * out[ch] / 255.0 + weight * colour[ch]);
        }
      }
  };
  if (!session.hasFunctional() || s.mode == RenderMode::Structural) {
    drawOverlays();
    return rgba;
  }
  // Classified as the 3D view classifies it (threshold and map per sign), at full opacity; with
  // a transparent threshold, activity below it is blended in by its fade and the
  // supra-threshold regions get an outline.
  FunctionalLayer layer = activationLayer(s, colormaps);
  layer.opacityScale = 1;
  FunctionalLayer hard = layer;
  hard.thresholdFloor = 1;
  const bool transparent = layer.thresholdFloor < 1;
  const auto clustered = session.clustered();  // the clusters the 3D view shows
  const engine::ActivityReader activity =
      session.study->activityReader(shownTimePoint(s), clustered.get());
  // Dual coding: the map's ramp blends the colour in, as it sets the 3D view's opacity. A model's
  // is its picture's z, the one shown now (a live run's changes with each volume, another
  // contrast's with the model panel), held while the slice is drawn.
  const auto model = session.study->sharedModel();
  const Volume* map = model ? &model->z : session.resources->scene.functional.opacityMap;
  layer.opacityMap = map;
  const std::size_t pixels = layers.functionalIndex.size();
  std::vector<std::uint8_t> supra(transparent ? pixels : 0, 0);
  for (std::size_t i = 0; i < pixels; ++i) {
    const std::int64_t v = layers.functionalIndex[i];
    if (v < 0) continue;
    const double a = activity(v);
    double mapValue = 0;
    if (map) {
      const Vec3 world = worldAtPixel(layers.plane, double(i % std::size_t(layers.plane.width)),
                                      double(i / std::size_t(layers.plane.width)));
      if (!sampleTrilinear(*map, map->grid.voxelFromWorld.transformPoint(world), mapValue))
        mapValue = std::numeric_limits<double>::quiet_NaN();
    }
    const ActivityColour c = classifyActivity(layer, a, mapValue);
    if (c.alpha <= 0) continue;
    double weight = 1;
    if (transparent) {
      supra[i] = activityShows(hard, a);
      weight = thresholdFade(std::min(std::abs(a), layer.maxMagnitude), thresholdFor(layer, a),
                             layer.thresholdFloor);
    }
    if (map) weight = c.alpha;  // the ramp (times the fade): opacityScale is 1 here
    std::uint8_t* out = &rgba[i * 4];
    const double colour[3] = {c.colour.r, c.colour.g, c.colour.b};
    for (int ch = 0; ch < 3; ++ch)
      out[ch] = toByte((1 - weight) * out[ch] / 255.0 + weight * colour[ch]);
  }
  if (transparent) outlineRegions(supra, w, h, rgba, {255, 255, 255});
  drawOverlays();
  if (highlight.labels && highlight.label > 0) {
    std::vector<std::uint8_t> inCluster(pixels, 0);
    for (std::size_t i = 0; i < pixels; ++i) {
      const std::int64_t v = layers.functionalIndex[i];
      inCluster[i] = v >= 0 && (*highlight.labels)[static_cast<std::size_t>(v)] == highlight.label;
    }
    outlineRegions(inCluster, w, h, rgba, {255, 230, 0});
  }
  return rgba;
}

Readout readoutAt(const Session& session, Vec3 world, std::int64_t time) {
  Readout r;
  r.world = world;
  const Volume& anatomy = session.data().anatomy;
  if (const auto voxel = nearestVoxel(anatomy.grid, world)) {
    r.anatomyVoxel = voxel->first;
    r.anatomyInside =
        sampleTrilinear(anatomy, anatomy.grid.voxelFromWorld.transformPoint(world), r.anatomyValue);
  }
  if (session.hasFunctional())
    if (const auto voxel = nearestVoxel(session.data().functional->grid(), world)) {
      r.functionalInside = true;
      r.functionalVoxel = voxel->first;
      r.functionalIndex = voxel->second;
      // A model's map is no time point of the run: its raw value is none.
      r.functionalValue = time == std::int64_t(engine::kModelMapTime)
                              ? std::numeric_limits<double>::quiet_NaN()
                              : session.data().functional->valueAt(time, voxel->second);
      r.activity = session.study->activityAt(time, voxel->second, session.clustered().get());
      if (const auto model = session.study->sharedModel())
        r.z = model->z.voxels[std::size_t(voxel->second)];
    }
  return r;
}

}  // namespace boldray::viewer
