// The fast renderer's tables: the kernel's views of the anatomy, the activity and dual coding,
// each with its classification table, rebuilt only when their inputs change.

#include "boldray/backends/cpu/fast_renderer_parts.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "boldray/backends/cpu/reference_stages.h"

namespace boldray::cpu {
namespace {

/// Fills a table over normalized position x ∈ [0, 1] with α'(x) (step-corrected) and
/// α'(x)·colour(x); `alphaAt(x, half)` gives the uncorrected opacity. With `negative`, the
/// second half (half 1) holds the same over that colour map (negative activity).
template <typename AlphaAt>
void buildLut(KernelLut& lut, const Colormap& colormap, const Colormap* negative, double stepRatio,
              AlphaAt&& alphaAt) {
  std::vector<std::array<double, 4>> entries(2 * kLutEntries);
  double peak[4] = {0, 0, 0, 0};
  for (int half = 0; half < (negative ? 2 : 1); ++half)
    for (int i = 0; i < kLutEntries; ++i) {
      const double x = static_cast<double>(i) / (kLutEntries - 1);
      const double a = correctOpacity(alphaAt(x, half), stepRatio);
      const Rgb c = (half ? *negative : colormap).lookup(x);
      auto& e = entries[static_cast<std::size_t>(half * kLutEntries + i)];
      e = {a, a * c.r, a * c.g, a * c.b};
      for (int ch = 0; ch < 4; ++ch) peak[ch] = std::max(peak[ch], e[ch]);
    }
  auto quantize = [&](std::size_t i, int ch) {
    if (!(peak[ch] > 0)) return std::uint32_t{0};
    return static_cast<std::uint32_t>(
        std::lround(std::clamp(entries[i][ch] / peak[ch], 0.0, 1.0) * 65535));
  };
  for (std::size_t i = 0; i < entries.size(); ++i) {
    lut.words[2 * i] = quantize(i, 0) | quantize(i, 1) << 16;
    lut.words[2 * i + 1] = quantize(i, 2) | quantize(i, 3) << 16;
  }
  for (int ch = 0; ch < 4; ++ch) lut.scale[ch] = static_cast<float>(peak[ch] / 65535);
  lut.gray = lut.scale[1] == lut.scale[2] && lut.scale[1] == lut.scale[3];
  for (std::size_t i = 0; i < entries.size() && lut.gray; ++i) {
    const std::uint32_t red = lut.words[2 * i] >> 16, greenBlue = lut.words[2 * i + 1];
    lut.gray = (greenBlue & 0xFFFF) == red && greenBlue >> 16 == red;
  }
}

}  // namespace

KernelVolume kernelVolume(const Volume* v) {
  KernelVolume k;
  if (!v) return k;
  k.voxels = v->voxels.data();
  for (int a = 0; a < 3; ++a) k.dims[a] = static_cast<std::int32_t>(v->grid.dims[a]);
  k.voxelFromWorld = v->grid.voxelFromWorld;
  return k;
}

bool sameGrid(const Grid& a, const Grid& b) {
  return a.dims == b.dims && maxAbsDifference(a.worldFromVoxel, b.worldFromVoxel) == 0;
}

bool anatomyHasColour(const Scene& scene) {
  return scene.anatomy.hasColour();
}

void prepareAnatomy(FastRenderer::Cache& c, const StructuralLayer& anat, double stepRatio,
                    bool bricked, KernelScene& k) {
  const LutKey key{anat.opacity, anat.colormap, anat.opacityScale, stepRatio};
  if (!(key == c.anatomyKey)) {
    buildLut(c.anatomyLut, *anat.colormap, nullptr, stepRatio,
             [&](double t, int) { return anat.opacityScale * anat.opacity->lookup(t); });
    c.anatomyKey = key;
  }
  k.anatomy = kernelVolume(anat.volume);
  if (bricked) {
    // The volume's own bricks when it is held that way, else a copy made once per anatomy.
    const BrickedVolume* bricks = anat.volume->bricked.get();
    if (!bricks) {
      if (!c.anatomyBricksMade) c.anatomyBricks = makeBricked(*anat.volume);
      c.anatomyBricksMade = true;
      bricks = &c.anatomyBricks;
    }
    k.anatomy.voxels = bricks->values.data();
    k.anatomy.compact = bricks->isCompact() ? bricks->compact.data() : nullptr;
    k.anatomy.compactOffset = bricks->compactOffset;
    k.anatomy.bricked = true;
    k.anatomy.bricks[0] = static_cast<std::int32_t>(bricks->bricks[0]);
    k.anatomy.bricks[1] = static_cast<std::int32_t>(bricks->bricks[1]);
  } else if (anat.volume->isBricked()) {
    if (c.linearAnatomyOf != anat.volume->bricked) {
      c.linearAnatomy = linearCopy(*anat.volume->bricked, anat.volume->grid);
      c.linearAnatomyOf = anat.volume->bricked;
    }
    k.anatomy.voxels = c.linearAnatomy.voxels.data();
  }
  k.windowMin = static_cast<float>(anat.window.min);
  k.windowMax = static_cast<float>(anat.window.max);
  k.windowToLut = static_cast<float>((kLutEntries - 1) / (anat.window.max - anat.window.min));
  k.anatomyLut = &c.anatomyLut;
  k.shading = anat.shading;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      k.voxelFromWorldLinear[row][col] =
          static_cast<float>(anat.volume->grid.voxelFromWorld.m[row][col]);
  k.shadeEpsilon =
      static_cast<float>(Shading::flatEpsilon(anat.window, anat.volume->grid.minSpacingMm()));
}

void prepareDualCoding(FastRenderer::Cache& c, const FunctionalLayer& func, double stepRatio,
                       KernelScene& k) {
  const LutKey key{nullptr, func.colormap, 1, 1, -1, 1};
  const LutKey negative{nullptr, func.negativeColormap, 1, 1, -1, 1};
  if (!(key == c.colourKey) || !(negative == c.negativeColourKey)) {
    buildLut(c.colourLut, *func.colormap, func.negativeColormap, 1.0,
             [](double, int) { return 1.0; });
    c.colourKey = key;
    c.negativeColourKey = negative;
  }
  k.colourLut = &c.colourLut;
  k.opacityMap = kernelVolume(func.opacityMap);
  const Mat4 mapFromFunctional =
      func.opacityMap->grid.voxelFromWorld * func.current->grid.worldFromVoxel;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 4; ++col)
      k.opacityFromFunctional[row][col] = static_cast<float>(mapFromFunctional.m[row][col]);
  k.opacityLow = static_cast<float>(func.opacityLow);
  k.opacityInvRange = static_cast<float>(1 / (func.opacityHigh - func.opacityLow));
  k.opacityScale = static_cast<float>(func.opacityScale);
  k.stepRatio = static_cast<float>(stepRatio);
  k.fadeFloor = static_cast<float>(func.thresholdFloor);
  k.fadeThreshold = static_cast<float>(std::min(func.threshold, 3.0e38));
  k.fadeNegativeThreshold = static_cast<float>(
      std::min(func.negativeColormap ? func.negativeThreshold : func.threshold, 3.0e38));
  k.maxMagnitude = static_cast<float>(func.maxMagnitude);
}

namespace {

/// The activity rules' table of `func` (either sign's half), rebuilt only when its keys change.
void activityLut(KernelLut& lut, LutKey& lastKey, LutKey& lastNegativeKey,
                 const FunctionalLayer& func, double stepRatio) {
  // A hard threshold leaves the table alone: a threshold move changes only the kernel's test.
  const bool fades = func.thresholdFloor < 1;
  const double negativeThreshold = func.negativeColormap ? func.negativeThreshold : func.threshold;
  const LutKey key{nullptr,
                   func.colormap,
                   func.opacityScale,
                   stepRatio,
                   fades ? func.threshold / func.maxMagnitude : 0,
                   fades ? func.thresholdFloor : 1};
  const LutKey negative{nullptr,
                        func.negativeColormap,
                        func.opacityScale,
                        stepRatio,
                        fades ? negativeThreshold / func.maxMagnitude : 0,
                        fades ? func.thresholdFloor : 1};
  if (!(key == lastKey) || !(negative == lastNegativeKey)) {
    buildLut(lut, *func.colormap, func.negativeColormap, stepRatio, [&](double m, int half) {
      const double threshold = half ? negativeThreshold : func.threshold;
      if (!std::isfinite(threshold)) return 0.0;  // a hidden sign: never looked up
      return func.opacityScale * m *
             thresholdFade(m * func.maxMagnitude, threshold, func.thresholdFloor);
    });
    lastKey = key;
    lastNegativeKey = negative;
  }
}

}  // namespace

void prepareOverlays(FastRenderer::Cache& c, const Scene& scene, double stepRatio, KernelScene& k) {
  k.overlayCount = static_cast<int>(scene.overlays.size());
  k.overlayMapBits = 0;
  const Mat4& worldFromBox = k.boxGrid->worldFromVoxel;
  for (std::size_t i = 0; i < scene.overlays.size(); ++i) {
    const OverlayLayer& layer = scene.overlays[i];
    FastRenderer::Cache::OverlayTables& t = c.overlayTables[i];
    KernelOverlay& o = k.overlays[i];
    o = {};
    o.volume = kernelVolume(layer.volume());
    const Mat4 layerFromBox = layer.volume()->grid.voxelFromWorld * worldFromBox;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col)
        o.fromBox[row][col] = static_cast<float>(layerFromBox.m[row][col]);
    o.blend = layer.blend;
    if (layer.labels) {
      // A few hundred entries at most: made every frame.
      const std::vector<Rgb>& colours = *layer.labelColours;
      const double a = correctOpacity(layer.labelOpacity, stepRatio);
      t.labelTable.assign(4 * colours.size(), 0.0f);
      for (std::size_t e = 1; e < colours.size(); ++e) {
        t.labelTable[4 * e] = static_cast<float>(a);
        t.labelTable[4 * e + 1] = static_cast<float>(a * colours[e].r);
        t.labelTable[4 * e + 2] = static_cast<float>(a * colours[e].g);
        t.labelTable[4 * e + 3] = static_cast<float>(a * colours[e].b);
      }
      o.labelTable = t.labelTable.data();
      o.labelEntries = static_cast<std::int32_t>(colours.size());
      continue;
    }
    const FunctionalLayer& map = layer.map;
    if (map.opacityScale > 0) k.overlayMapBits |= 1 << i;
    activityLut(t.lut, t.key, t.negativeKey, map, stepRatio);
    o.lut = &t.lut;
    o.threshold = static_cast<float>(visibleFrom(map, 1.0));
    o.signedValues = map.negativeColormap != nullptr;
    o.negativeThreshold = static_cast<float>(visibleFrom(map, -1.0));
    o.magnitudeToLut = static_cast<float>((kLutEntries - 1) / map.maxMagnitude);
  }
}

void prepareFunctional(FastRenderer::Cache& c, const FunctionalLayer& func, double stepRatio,
                       bool perSample, KernelScene& k) {
  activityLut(c.functionalLut, c.functionalKey, c.negativeKey, func, stepRatio);
  k.current = kernelVolume(func.current);
  k.baseline = kernelVolume(func.baseline);
  k.difference = kernelVolume(func.difference);
  if (!func.difference && !perSample &&
      func.current->voxels.size() == func.baseline->voxels.size()) {
    // One subtraction per functional voxel per time point buys one trilinear sample instead of
    // two at every functional sample (and keeps the buffer: no allocation per time point).
    if (!c.frameDifferenceMade) {
      const float* current = func.current->voxels.data();
      const float* baseline = func.baseline->voxels.data();
      c.frameDifference.grid = func.current->grid;
      c.frameDifference.voxels.resize(func.current->voxels.size());
      float* difference = c.frameDifference.voxels.data();
      parallel::forRanges(std::size_t{0}, c.frameDifference.voxels.size(), std::size_t{1} << 15,
                          [&](std::size_t b, std::size_t e) {
                            for (std::size_t i = b; i < e; ++i)
                              difference[i] = current[i] - baseline[i];
                          });
      c.frameDifferenceMade = true;
    }
    k.difference = kernelVolume(&c.frameDifference);
  }
  k.threshold = static_cast<float>(visibleFrom(func, 1.0));
  k.signedActivity = func.negativeColormap != nullptr;
  k.negativeThreshold = static_cast<float>(visibleFrom(func, -1.0));
  k.magnitudeToLut = static_cast<float>((kLutEntries - 1) / func.maxMagnitude);
  k.functionalLut = &c.functionalLut;
  k.opacityMap = {};
  if (func.opacityMap) prepareDualCoding(c, func, stepRatio, k);
}

}  // namespace boldray::cpu
