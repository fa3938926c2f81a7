#include "boldray/backends/cpu/fast_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/cpu/reference_stages.h"
#include "boldray/volume/bricked_volume.h"

namespace boldray::cpu {
namespace {

constexpr int kTileSize = 16;

/// Rebuilt only when its inputs change: a few thousand table entries, no voxels.
struct LutKey {
  const OpacityTable* opacity = nullptr;
  const Colormap* colormap = nullptr;
  double opacityScale = -1, stepRatio = -1;
  /// A transparent threshold's fade is in the activity's table: its threshold relative to the
  /// full-colour magnitude, and its floor (0, 1 with a hard threshold).
  double relativeThreshold = 0, thresholdFloor = 1;
  bool operator==(const LutKey&) const = default;
};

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

/// The maximum intensity projection of the activity over a tile, blended over what the kernel
/// drew there (or the background). Scalar: the functional box is small, and this is the
/// reference's own code, so both renderers agree exactly on it.
void projectActivity(const Scene& scene, const RenderParams& params, const CameraFrame& camera,
                     const tbb::blocked_range2d<int>& tile, Frame& frame) {
  const bool overKernel = params.mode != RenderMode::Functional;
  for (int y = tile.rows().begin(); y < tile.rows().end(); ++y)
    for (int x = tile.cols().begin(); x < tile.cols().end(); ++x) {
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

struct FastRenderer::Cache {
  // Own copies of the anatomy, made once per anatomy (SceneChange::Data): bricks of a float
  // one, or a float one of a bricked one for the linear layout.
  BrickedVolume anatomyBricks;
  bool anatomyBricksMade = false;
  Volume linearAnatomy;
  std::shared_ptr<const BrickedVolume> linearAnatomyOf;
  LutKey anatomyKey, functionalKey, negativeKey, colourKey, negativeColourKey;
  KernelLut anatomyLut, functionalLut, colourLut;  // colourLut: dual coding's colours
  // Grids built here when the scene brings none.
  MacrocellGrid ownAnatomyCells, ownActivityCells;
  bool ownAnatomyMade = false, ownActivityMade = false;
  // current − baseline of the time point shown, formed once per time point.
  Volume frameDifference;
  bool frameDifferenceMade = false;
  // The skip grids of the last frame, kept until the scene or the mode changes.
  std::vector<std::uint8_t> visible;
  std::vector<std::uint8_t> coarseVisible;
  KernelSkipGrid skip, coarseSkip;
  /// Per coarse cell that shows, the box of its fine cells that show (fine cells, inclusive):
  /// what a frame projects to find the tiles whose rays can meet anything.
  std::vector<CellBox> visibleBoxes;
  bool skipMade = false;
  RenderMode skipMode = RenderMode::Structural;
  // Which activity cells each anatomy cell overlaps (combined mode); depends on the grids only.
  Grid mapAnatomyGrid, mapFunctionalGrid;
  std::vector<std::array<std::int32_t, 6>> anatomyToActivityCells;
  ReferenceRenderer fallback;
  // Incremental playback: the last frame drawn, the view it was drawn from and its skip grid.
  std::vector<float> lastRgba;
  std::vector<std::uint8_t> lastVisible;
  OrbitCamera lastCamera;
  RenderParams lastParams;
  int lastWidth = 0, lastHeight = 0;
  bool lastValid = false;

  /// Forgets what `changes` makes stale.
  void invalidate(SceneChange changes) {
    if (any(changes, SceneChange::Appearance | SceneChange::Data)) lastValid = false;
    if (any(changes, SceneChange::Data)) {
      anatomyBricksMade = ownAnatomyMade = false;
      anatomyBricks = {};
      linearAnatomyOf.reset();
    }
    if (any(changes, SceneChange::Data | SceneChange::TimePoint))
      frameDifferenceMade = ownActivityMade = false;
    if (changes != SceneChange::None) skipMade = false;
    if (any(changes, SceneChange::Appearance | SceneChange::Data))
      anatomyKey = functionalKey = negativeKey = colourKey = negativeColourKey = {};
  }
};

namespace {

/// The anatomy's kernel view: its layout, window, table and shading constants.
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

/// Dual coding's kernel view: the opacity map, where functional voxels fall in it, its ramp,
/// and a table of colours alone (opacity 1, uncorrected: the kernel makes the opacity).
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

/// The activity's kernel view: volumes, thresholds and table.
void prepareFunctional(FastRenderer::Cache& c, const FunctionalLayer& func, double stepRatio,
                       bool perSample, KernelScene& k) {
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
  if (!(key == c.functionalKey) || !(negative == c.negativeKey)) {
    buildLut(c.functionalLut, *func.colormap, func.negativeColormap, stepRatio,
             [&](double m, int half) {
               const double threshold = half ? negativeThreshold : func.threshold;
               if (!std::isfinite(threshold)) return 0.0;  // a hidden sign: never looked up
               return func.opacityScale * m *
                      thresholdFade(m * func.maxMagnitude, threshold, func.thresholdFloor);
             });
    c.functionalKey = key;
    c.negativeKey = negative;
  }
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
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, c.frameDifference.voxels.size(), 1 << 15),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i)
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

/// For each anatomy cell, the box of activity cells its world box overlaps (once per pair of
/// grids).
void mapAnatomyToActivityCells(FastRenderer::Cache& c, const MacrocellGrid& anatomyCells,
                               const MacrocellGrid& activityCells, const Grid& ag, const Grid& fg) {
  const auto cellCount = static_cast<std::size_t>(anatomyCells.cellCount());
  if (sameGrid(c.mapAnatomyGrid, ag) && sameGrid(c.mapFunctionalGrid, fg) &&
      c.anatomyToActivityCells.size() == cellCount)
    return;
  c.mapAnatomyGrid = ag;
  c.mapFunctionalGrid = fg;
  c.anatomyToActivityCells.resize(cellCount);
  const Mat4 funcFromAnat = fg.voxelFromWorld * ag.worldFromVoxel;
  const double s = anatomyCells.cellVoxels, fs = activityCells.cellVoxels;
  for (std::int64_t z = 0; z < anatomyCells.cells[2]; ++z)
    for (std::int64_t y = 0; y < anatomyCells.cells[1]; ++y)
      for (std::int64_t x = 0; x < anatomyCells.cells[0]; ++x) {
        double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
        for (int corner = 0; corner < 8; ++corner) {
          const Vec3 pa{(x + (corner & 1)) * s - 0.5, (y + ((corner >> 1) & 1)) * s - 0.5,
                        (z + ((corner >> 2) & 1)) * s - 0.5};
          const Vec3 pf = funcFromAnat.transformPoint(pa);
          for (int a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], pf[a]), hi[a] = std::max(hi[a], pf[a]);
        }
        std::array<std::int32_t, 6> range{};
        for (int a = 0; a < 3; ++a) {
          // The activity cells whose sample positions [c·fs − 0.5, c·fs + fs − 0.5) overlap the
          // box. No margin is needed: a cell's range already covers every voxel its samples
          // touch, with half a voxel to spare for rounding. A box wholly outside maps to an
          // empty range.
          const double n = static_cast<double>(activityCells.cells[a]);
          const double first = std::floor((lo[a] + 0.5) / fs);
          const double last = std::floor((hi[a] + 0.5) / fs);
          range[a] = static_cast<std::int32_t>(std::clamp(first, 0.0, n));
          range[a + 3] = static_cast<std::int32_t>(std::clamp(last, -1.0, n - 1));
        }
        c.anatomyToActivityCells[static_cast<std::size_t>(anatomyCells.index(x, y, z))] = range;
      }
}

/// Sets kSameAround on every visible cell whose neighbours in the grid carry its bits.
void markSameAround(std::vector<std::uint8_t>& visible, const std::int32_t cells[3]) {
  constexpr std::uint8_t kBits = KernelSkipGrid::kAnatomyVisible | KernelSkipGrid::kActivityVisible;
  const auto at = [&](std::int32_t x, std::int32_t y, std::int32_t z) -> std::uint8_t& {
    return visible[static_cast<std::size_t>(x + cells[0] * (y + cells[1] * z))];
  };
  for (std::int32_t z = 0; z < cells[2]; ++z)
    for (std::int32_t y = 0; y < cells[1]; ++y)
      for (std::int32_t x = 0; x < cells[0]; ++x) {
        const std::uint8_t bits = at(x, y, z) & kBits;
        bool same = bits != 0;
        for (std::int32_t nz = std::max(z - 1, 0); same && nz <= std::min(z + 1, cells[2] - 1);
             ++nz)
          for (std::int32_t ny = std::max(y - 1, 0); same && ny <= std::min(y + 1, cells[1] - 1);
               ++ny)
            for (std::int32_t nx = std::max(x - 1, 0); same && nx <= std::min(x + 1, cells[0] - 1);
                 ++nx)
              same = (at(nx, ny, nz) & kBits) == bits;
        if (same) at(x, y, z) |= KernelSkipGrid::kSameAround;
      }
}

/// The coarse level of the skip grid: 4³ fine cells each, a few hundred bytes.
void buildCoarseSkip(FastRenderer::Cache& c) {
  constexpr int kCoarse = 4;
  const KernelSkipGrid& fine = c.skip;
  KernelSkipGrid& coarse = c.coarseSkip;
  for (int a = 0; a < 3; ++a) coarse.cells[a] = (fine.cells[a] + kCoarse - 1) / kCoarse;
  coarse.cellVoxels = fine.cellVoxels * kCoarse;
  c.coarseVisible.assign(
      static_cast<std::size_t>(coarse.cells[0]) * coarse.cells[1] * coarse.cells[2] + 3, 0);
  const std::size_t coarseCount =
      static_cast<std::size_t>(coarse.cells[0]) * coarse.cells[1] * coarse.cells[2];
  std::vector<CellBox> boxes(coarseCount);
  for (std::int32_t z = 0; z < fine.cells[2]; ++z)
    for (std::int32_t y = 0; y < fine.cells[1]; ++y)
      for (std::int32_t x = 0; x < fine.cells[0]; ++x) {
        if (!c.visible[static_cast<std::size_t>(x + fine.cells[0] * (y + fine.cells[1] * z))])
          continue;
        const auto i = static_cast<std::size_t>(
            x / kCoarse + coarse.cells[0] * (y / kCoarse + coarse.cells[1] * (z / kCoarse)));
        auto& box = boxes[i];
        if (!c.coarseVisible[i]) box = {x, y, z, x, y, z};
        c.coarseVisible[i] = 1;
        box = {std::min(box[0], x), std::min(box[1], y), std::min(box[2], z),
               std::max(box[3], x), std::max(box[4], y), std::max(box[5], z)};
      }
  c.visibleBoxes.clear();
  for (std::size_t i = 0; i < coarseCount; ++i)
    if (c.coarseVisible[i]) c.visibleBoxes.push_back(boxes[i]);
  coarse.visible = c.coarseVisible.data();
  c.skip.coarse = &coarse;
}

/// Empty-space skipping: which cells of the marching grid can show — the anatomy's ranges
/// against the window, the activity's against the thresholds — from the per-cell ranges only.
void prepareSkipping(FastRenderer::Cache& c, const Scene& scene, RenderMode mode,
                     const KernelScene& k) {
  const StructuralLayer& anat = scene.anatomy;
  const FunctionalLayer& func = scene.functional;
  const bool functionalMode = mode == RenderMode::Functional;
  // Value ranges: the scene's, or built here (anatomy once per volume, activity per time point).
  const MacrocellGrid* anatomyCells = anat.cells;
  if (k.anatomyOn && !anatomyCells) {
    if (!c.ownAnatomyMade) c.ownAnatomyCells = buildMacrocellGrid(*anat.volume, kAnatomyCellVoxels);
    c.ownAnatomyMade = true;
    anatomyCells = &c.ownAnatomyCells;
  }
  const MacrocellGrid* activityCells = func.activityCells;
  if (k.functionalOn && !activityCells) {
    if (!c.ownActivityMade)
      c.ownActivityCells =
          func.difference
              ? buildMacrocellGrid(*func.difference, kActivityCellVoxels)
              : buildDifferenceMacrocellGrid(*func.current, *func.baseline, kActivityCellVoxels);
    c.ownActivityMade = true;
    activityCells = &c.ownActivityCells;
  }
  const bool anatomyShows = k.anatomyOn && anat.opacityScale > 0;
  const bool activityOn = k.functionalOn && func.opacityScale > 0;
  auto activityVisible = [&](std::size_t cell) {
    return activityOn && activityCanShow(func, activityCells->low(cell), activityCells->high(cell));
  };
  const MacrocellGrid& marching = functionalMode ? *activityCells : *anatomyCells;
  const auto cellCount = static_cast<std::size_t>(marching.cellCount());
  c.skip = {};
  // 3 bytes of padding: the kernel reads the table with 32-bit loads at byte offsets.
  c.visible.assign(cellCount + 3, 0);
  if (functionalMode) {
    for (std::size_t i = 0; i < cellCount; ++i) c.visible[i] = activityVisible(i);
  } else {
    for (std::size_t i = 0; i < cellCount; ++i)
      c.visible[i] = anatomyShows && anatomyCells->high(i) >= anat.window.min &&
                             anatomyCells->low(i) <= anat.window.max
                         ? KernelSkipGrid::kAnatomyVisible
                         : 0;
    if (activityOn) {
      mapAnatomyToActivityCells(c, *anatomyCells, *activityCells, anat.volume->grid,
                                func.current->grid);
      // Each anatomy cell also says whether any activity can show in it, so the kernel
      // samples the functional volumes only there (activation is sparse: most of the brain
      // then costs what structural mode costs).
      for (std::size_t i = 0; i < cellCount; ++i) {
        const auto& r = c.anatomyToActivityCells[i];
        bool active = false;
        for (std::int32_t fz = r[2]; fz <= r[5] && !active; ++fz)
          for (std::int32_t fy = r[1]; fy <= r[4] && !active; ++fy)
            for (std::int32_t fx = r[0]; fx <= r[3] && !active; ++fx)
              active = activityVisible(static_cast<std::size_t>(activityCells->index(fx, fy, fz)));
        if (active) c.visible[i] |= KernelSkipGrid::kActivityVisible;
      }
      c.skip.activityMarked = true;
    }
  }
  c.skip.visible = c.visible.data();
  for (int a = 0; a < 3; ++a) c.skip.cells[a] = static_cast<std::int32_t>(marching.cells[a]);
  c.skip.cellVoxels = marching.cellVoxels;
  markSameAround(c.visible, c.skip.cells);
  buildCoarseSkip(c);
  c.skipMade = true;
  c.skipMode = mode;
}

/// Adds `box` (fine cells of `skip`, in `grid`'s voxel space) to the box of each tile
/// (kTileSize squares, row-major) under its screen rectangle, one pixel wider. A ray through a
/// pixel the rectangle does not hold meets none of those cells. False when a corner is behind
/// the eye: every tile must then be cast.
bool markTilesUnder(const CellBox& box, const KernelSkipGrid& skip, const Grid& grid,
                    const CameraFrame& view, std::vector<CellBox>& tiles) {
  const int tilesX = (view.width + kTileSize - 1) / kTileSize;
  const int tilesY = (view.height + kTileSize - 1) / kTileSize;
  const double s = skip.cellVoxels;
  const double sx = view.tanHalfFovY * view.aspect, sy = view.tanHalfFovY;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (int corner = 0; corner < 8; ++corner) {
    // Cell c holds positions [c·s − ½, c·s + s − ½) per axis.
    const auto edge = [&](int a) { return (corner >> a & 1 ? box[a + 3] + 1 : box[a]) * s - 0.5; };
    const Vec3 fromEye =
        grid.worldFromVoxel.transformPoint(Vec3{edge(0), edge(1), edge(2)}) - view.eyeWorld;
    const double depth = dot(fromEye, view.forwardWorld);
    if (!(depth > 1e-6)) return false;
    const double px = (dot(fromEye, view.rightWorld) / depth / sx + 1) * 0.5 * view.width;
    const double py = (1 - dot(fromEye, view.upWorld) / depth / sy) * 0.5 * view.height;
    lo[0] = std::min(lo[0], px), hi[0] = std::max(hi[0], px);
    lo[1] = std::min(lo[1], py), hi[1] = std::max(hi[1], py);
  }
  const auto tileOf = [](double p, int count) {
    return std::clamp(static_cast<int>(std::floor(p / kTileSize)), 0, count - 1);
  };
  if (hi[0] < -1 || lo[0] > view.width + 1 || hi[1] < -1 || lo[1] > view.height + 1)
    return true;  // off screen
  for (int ty = tileOf(lo[1] - 1, tilesY); ty <= tileOf(hi[1] + 1, tilesY); ++ty)
    for (int tx = tileOf(lo[0] - 1, tilesX); tx <= tileOf(hi[0] + 1, tilesX); ++tx) {
      CellBox& tile = tiles[static_cast<std::size_t>(ty * tilesX + tx)];
      if (!holdsCells(tile)) {
        tile = box;
        continue;
      }
      for (int a = 0; a < 3; ++a)
        tile[a] = std::min(tile[a], box[a]), tile[a + 3] = std::max(tile[a + 3], box[a + 3]);
    }
  return true;
}

std::vector<CellBox> noTiles(const CameraFrame& view) {
  const int tilesX = (view.width + kTileSize - 1) / kTileSize;
  const int tilesY = (view.height + kTileSize - 1) / kTileSize;
  return std::vector<CellBox>(static_cast<std::size_t>(tilesX) * tilesY, kNoCells);
}

/// Incremental playback: the tiles whose rays can meet a cell where activity shows at the old
/// or the new time point. A ray that meets none of them samples only the anatomy (the kernel
/// samples activity only in cells that carry its bit), the same at both time points, so its
/// pixel is the previous frame's. Empty when every tile must be cast.
std::vector<CellBox> tilesMeetingActivity(const std::vector<std::uint8_t>& before,
                                          const std::vector<std::uint8_t>& after,
                                          const KernelSkipGrid& skip, bool functionalMode,
                                          const Grid& grid, const CameraFrame& view) {
  std::vector<CellBox> tiles = noTiles(view);
  const std::uint8_t bit = functionalMode ? 1 : KernelSkipGrid::kActivityVisible;
  for (std::int32_t z = 0; z < skip.cells[2]; ++z)
    for (std::int32_t y = 0; y < skip.cells[1]; ++y)
      for (std::int32_t x = 0; x < skip.cells[0]; ++x) {
        const auto i = static_cast<std::size_t>(x + skip.cells[0] * (y + skip.cells[1] * z));
        if ((before[i] | after[i]) & bit &&
            !markTilesUnder({x, y, z, x, y, z}, skip, grid, view, tiles))
          return {};
      }
  return tiles;
}

/// Per tile, the box of the cells that show (`boxes`, Cache::visibleBoxes) its rays can meet: a
/// tile with none is the background, as the kernel would draw it from no samples, and the
/// others' rays march only through their box. Empty when every tile must be cast whole.
std::vector<CellBox> tilesReached(const std::vector<CellBox>& boxes, const KernelSkipGrid& skip,
                                  const Grid& grid, const CameraFrame& view) {
  std::vector<CellBox> tiles = noTiles(view);
  for (const auto& box : boxes)
    if (!markTilesUnder(box, skip, grid, view, tiles)) return {};
  return tiles;
}

/// The background, alpha 0, over pixels [x0, x1) × [y0, y1) (all of them by default).
void fillBackground(const RenderParams& params, Frame& frame, int x0 = 0, int y0 = 0,
                    int x1 = std::numeric_limits<int>::max(),
                    int y1 = std::numeric_limits<int>::max()) {
  for (int y = y0; y < std::min(y1, frame.height); ++y)
    for (int x = x0; x < std::min(x1, frame.width); ++x) {
      float* p = frame.pixel(x, y);
      p[0] = params.background.r, p[1] = params.background.g, p[2] = params.background.b, p[3] = 0;
    }
}

/// Copies pixels [x0, x1) × [y0, y1) of one frame's RGBA (`width` pixels a row) into another.
void copyTile(const std::vector<float>& from, std::vector<float>& to, int width, int x0, int y0,
              int x1, int y1) {
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = (std::size_t(y) * width + x0) * 4;
    std::copy(from.begin() + row, from.begin() + row + std::size_t(x1 - x0) * 4, to.begin() + row);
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
      (k.functionalOn && scene.functional.current->grid.voxelCount() >= kMaxVoxels)) {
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
  if (skipping_ && (k.anatomyOn || k.functionalOn)) {
    if (!c.skipMade || c.skipMode != params.mode) prepareSkipping(c, scene, params.mode, k);
    k.skip = c.skip;
  }

  k.setRays();
  k.ceiling = ceiling_;
  std::atomic<std::int64_t> samples{0};
  k.sampleCounter = &samples;
  const bool kernelDraws = k.anatomyOn || k.functionalOn;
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
  tbb::parallel_for(0, tilesX * tilesY, [&](int t) {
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
      if (projected)
        projectActivity(scene, params, k.camera, tbb::blocked_range2d<int>(y0, y1, x0, x1), frame);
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
