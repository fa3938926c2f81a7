#pragma once
// The fast renderer's parts (fast_renderer.cpp draws with them): the state it keeps between
// frames (FastRenderer::Cache), the kernel's tables (fast_tables.cpp), the skip grid
// (fast_skip_grid.cpp) and the tile planning (fast_tiles.cpp). Internal to boldray::cpu.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "boldray/backends/cpu/fast_kernel.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/volume/bricked_volume.h"

namespace boldray::cpu {

/// Pixels a side of the tiles a frame is cast in (and incremental playback re-casts).
inline constexpr int kTileSize = 16;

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
  /// Per overlay layer: its activity table (a map) or label table, and which of its cells each
  /// marching cell overlaps (for the grids it was made for).
  struct OverlayTables {
    LutKey key, negativeKey;
    KernelLut lut;
    std::vector<float> labelTable;
    Grid cellsMarchingGrid, cellsLayerGrid;
    std::vector<CellBox> cellsOfMarching;
    MacrocellGrid ownCells;  ///< the layer's value ranges, when the scene brings none
    bool ownCellsMade = false;
    /// A map's cells (of its own grid, `ownCells` or the scene's) where it can show, 1 byte
    /// each (+3 for 32-bit loads); made with the overlay mask. Empty for labels.
    std::vector<std::uint8_t> cellShows;
    std::int32_t cellDims[3] = {};
    int cellVoxels = 1;
  };
  std::array<OverlayTables, kMaxOverlays> overlayTables;
  std::vector<std::uint8_t> overlayMask;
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
    if (changes != SceneChange::None) {
      skipMade = false;
      for (OverlayTables& t : overlayTables) t.ownCellsMade = false;
    }
    if (any(changes, SceneChange::Appearance | SceneChange::Data)) {
      anatomyKey = functionalKey = negativeKey = colourKey = negativeColourKey = {};
      for (OverlayTables& t : overlayTables) t.key = t.negativeKey = {};
    }
  }
};

// fast_tables.cpp

KernelVolume kernelVolume(const Volume* v);

bool sameGrid(const Grid& a, const Grid& b);

bool anatomyHasColour(const Scene& scene);

/// The anatomy's kernel view: its layout, window, table and shading constants.
void prepareAnatomy(FastRenderer::Cache& c, const StructuralLayer& anat, double stepRatio,
                    bool bricked, KernelScene& k);

/// Dual coding's kernel view: the opacity map, where functional voxels fall in it, its ramp,
/// and a table of colours alone (opacity 1, uncorrected: the kernel makes the opacity).
void prepareDualCoding(FastRenderer::Cache& c, const FunctionalLayer& func, double stepRatio,
                       KernelScene& k);

/// The overlay layers' kernel views: volumes, where the box's voxels fall in them, tables.
/// After `k.boxGrid` is set.
void prepareOverlays(FastRenderer::Cache& c, const Scene& scene, double stepRatio, KernelScene& k);

/// The activity's kernel view: volumes, thresholds and table.
void prepareFunctional(FastRenderer::Cache& c, const FunctionalLayer& func, double stepRatio,
                       bool perSample, KernelScene& k);

// fast_skip_grid.cpp

/// For each anatomy cell, the box of activity cells its world box overlaps (once per pair of
/// grids).
void mapAnatomyToActivityCells(FastRenderer::Cache& c, const MacrocellGrid& anatomyCells,
                               const MacrocellGrid& activityCells, const Grid& ag, const Grid& fg);

/// Sets kSameAround on every visible cell whose neighbours in the grid carry its bits (and, with
/// an overlay mask, its overlays).
void markSameAround(std::vector<std::uint8_t>& visible, const std::int32_t cells[3],
                    const std::vector<std::uint8_t>* overlayMask = nullptr);

/// The coarse level of the skip grid: 4³ fine cells each, a few hundred bytes.
void buildCoarseSkip(FastRenderer::Cache& c);

/// Empty-space skipping: which cells of the marching grid can show — the anatomy's ranges
/// against the window, the activity's against the thresholds — from the per-cell ranges only.
void prepareSkipping(FastRenderer::Cache& c, const Scene& scene, RenderMode mode,
                     const KernelScene& k);

// fast_tiles.cpp

/// Adds `box` (fine cells of `skip`, in `grid`'s voxel space) to the box of each tile
/// (kTileSize squares, row-major) under its screen rectangle, one pixel wider. A ray through a
/// pixel the rectangle does not hold meets none of those cells. False when a corner is behind
/// the eye: every tile must then be cast.
bool markTilesUnder(const CellBox& box, const KernelSkipGrid& skip, const Grid& grid,
                    const CameraFrame& view, std::vector<CellBox>& tiles);

std::vector<CellBox> noTiles(const CameraFrame& view);

/// Incremental playback: the tiles whose rays can meet a cell where activity shows at the old
/// or the new time point. A ray that meets none of them samples only the anatomy (the kernel
/// samples activity only in cells that carry its bit), the same at both time points, so its
/// pixel is the previous frame's. Empty when every tile must be cast.
std::vector<CellBox> tilesMeetingActivity(const std::vector<std::uint8_t>& before,
                                          const std::vector<std::uint8_t>& after,
                                          const KernelSkipGrid& skip, bool functionalMode,
                                          const Grid& grid, const CameraFrame& view);

/// Per tile, the box of the cells that show (`boxes`, Cache::visibleBoxes) its rays can meet: a
/// tile with none is the background, as the kernel would draw it from no samples, and the
/// others' rays march only through their box. Empty when every tile must be cast whole.
std::vector<CellBox> tilesReached(const std::vector<CellBox>& boxes, const KernelSkipGrid& skip,
                                  const Grid& grid, const CameraFrame& view);

/// The background, alpha 0, over pixels [x0, x1) × [y0, y1) (all of them by default).
void fillBackground(const RenderParams& params, Frame& frame, int x0 = 0, int y0 = 0,
                    int x1 = std::numeric_limits<int>::max(),
                    int y1 = std::numeric_limits<int>::max());

/// Copies pixels [x0, x1) × [y0, y1) of one frame's RGBA (`width` pixels a row) into another.
void copyTile(const std::vector<float>& from, std::vector<float>& to, int width, int x0, int y0,
              int x1, int y1);

}  // namespace boldray::cpu
