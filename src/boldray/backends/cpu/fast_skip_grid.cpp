// The fast renderer's skip grid: which cells of the marching grid can show, from the per-cell
// value ranges against the window and the thresholds, at two levels.

#include "boldray/backends/cpu/fast_renderer_parts.h"

#include <algorithm>
#include <cmath>

namespace boldray::cpu {

namespace {

/// For each cell of `from` (on grid `fg`), the box of cells of `to` (on grid `tg`) its world box
/// overlaps.
void cellBoxesOver(const MacrocellGrid& from, const MacrocellGrid& to, const Grid& fg,
                   const Grid& tg, std::vector<CellBox>& out) {
  out.resize(static_cast<std::size_t>(from.cellCount()));
  const Mat4 toFromFrom = tg.voxelFromWorld * fg.worldFromVoxel;
  const double s = from.cellVoxels, ts = to.cellVoxels;
  for (std::int64_t z = 0; z < from.cells[2]; ++z)
    for (std::int64_t y = 0; y < from.cells[1]; ++y)
      for (std::int64_t x = 0; x < from.cells[0]; ++x) {
        double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
        for (int corner = 0; corner < 8; ++corner) {
          const Vec3 pf{(x + (corner & 1)) * s - 0.5, (y + ((corner >> 1) & 1)) * s - 0.5,
                        (z + ((corner >> 2) & 1)) * s - 0.5};
          const Vec3 pt = toFromFrom.transformPoint(pf);
          for (int a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], pt[a]), hi[a] = std::max(hi[a], pt[a]);
        }
        CellBox range{};
        for (int a = 0; a < 3; ++a) {
          // The cells of `to` whose sample positions [c·ts − 0.5, c·ts + ts − 0.5) overlap the
          // box. No margin is needed: a cell's range already covers every voxel its samples
          // touch, with half a voxel to spare for rounding. A box wholly outside maps to an
          // empty range.
          const double n = static_cast<double>(to.cells[a]);
          const double first = std::floor((lo[a] + 0.5) / ts);
          const double last = std::floor((hi[a] + 0.5) / ts);
          range[a] = static_cast<std::int32_t>(std::clamp(first, 0.0, n));
          range[a + 3] = static_cast<std::int32_t>(std::clamp(last, -1.0, n - 1));
        }
        out[static_cast<std::size_t>(from.index(x, y, z))] = range;
      }
}

/// Whether `visible(cell)` holds for some cell of `cells` in `box`.
template <typename Visible>
bool anyIn(const MacrocellGrid& cells, const CellBox& box, Visible&& visible) {
  for (std::int32_t z = box[2]; z <= box[5]; ++z)
    for (std::int32_t y = box[1]; y <= box[4]; ++y)
      for (std::int32_t x = box[0]; x <= box[3]; ++x)
        if (visible(static_cast<std::size_t>(cells.index(x, y, z)))) return true;
  return false;
}

/// Marks the cells of `marching` (on `grid`) where each overlay can show: bit i of
/// `c.overlayMask`, and kOverlayVisible in `c.visible`.
void markOverlays(FastRenderer::Cache& c, const Scene& scene, const MacrocellGrid& marching,
                  const Grid& grid) {
  const auto cellCount = static_cast<std::size_t>(marching.cellCount());
  c.overlayMask.assign(cellCount + 3, 0);
  for (std::size_t i = 0; i < scene.overlays.size(); ++i) {
    const OverlayLayer& layer = scene.overlays[i];
    FastRenderer::Cache::OverlayTables& t = c.overlayTables[i];
    if (!layer.cells && !t.ownCellsMade) {
      t.ownCells = buildMacrocellGrid(*layer.volume(), kActivityCellVoxels);
      t.ownCellsMade = true;
    }
    const MacrocellGrid& cells = layer.cells ? *layer.cells : t.ownCells;
    const Grid& layerGrid = layer.volume()->grid;
    if (!sameGrid(t.cellsMarchingGrid, grid) || !sameGrid(t.cellsLayerGrid, layerGrid) ||
        t.cellsOfMarching.size() != cellCount) {
      cellBoxesOver(marching, cells, grid, layerGrid, t.cellsOfMarching);
      t.cellsMarchingGrid = grid;
      t.cellsLayerGrid = layerGrid;
    }
    const bool shows = layer.labels ? layer.labelOpacity > 0 : layer.map.opacityScale > 0;
    t.cellShows.clear();
    if (!shows) continue;
    // Labels: a colour index above 0; a map: a value its rules show.
    const auto count = static_cast<std::size_t>(cells.cellCount());
    t.cellShows.assign(count + 3, 0);
    for (std::size_t cell = 0; cell < count; ++cell)
      t.cellShows[cell] = layer.labels
                              ? cells.high(cell) > 0
                              : activityCanShow(layer.map, cells.low(cell), cells.high(cell));
    for (int a = 0; a < 3; ++a) t.cellDims[a] = static_cast<std::int32_t>(cells.cells[a]);
    t.cellVoxels = cells.cellVoxels;
    const auto visible = [&](std::size_t cell) { return t.cellShows[cell] != 0; };
    for (std::size_t m = 0; m < cellCount; ++m)
      if (anyIn(cells, t.cellsOfMarching[m], visible)) {
        c.overlayMask[m] |= static_cast<std::uint8_t>(1u << i);
        c.visible[m] |= KernelSkipGrid::kOverlayVisible;
      }
  }
  c.skip.overlayMask = c.overlayMask.data();
  c.skip.activityMarked = true;
}

}  // namespace

void mapAnatomyToActivityCells(FastRenderer::Cache& c, const MacrocellGrid& anatomyCells,
                               const MacrocellGrid& activityCells, const Grid& ag, const Grid& fg) {
  const auto cellCount = static_cast<std::size_t>(anatomyCells.cellCount());
  if (sameGrid(c.mapAnatomyGrid, ag) && sameGrid(c.mapFunctionalGrid, fg) &&
      c.anatomyToActivityCells.size() == cellCount)
    return;
  c.mapAnatomyGrid = ag;
  c.mapFunctionalGrid = fg;
  cellBoxesOver(anatomyCells, activityCells, ag, fg, c.anatomyToActivityCells);
}

void markSameAround(std::vector<std::uint8_t>& visible, const std::int32_t cells[3],
                    const std::vector<std::uint8_t>* overlayMask) {
  constexpr std::uint8_t kBits = KernelSkipGrid::kAnatomyVisible |
                                 KernelSkipGrid::kActivityVisible | KernelSkipGrid::kOverlayVisible;
  const auto at = [&](std::int32_t x, std::int32_t y, std::int32_t z) -> std::uint8_t& {
    return visible[static_cast<std::size_t>(x + cells[0] * (y + cells[1] * z))];
  };
  // A cell's bits and its overlays, as one number.
  const auto key = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
    const auto i = static_cast<std::size_t>(x + cells[0] * (y + cells[1] * z));
    return (visible[i] & kBits) | (overlayMask ? (*overlayMask)[i] << 8 : 0);
  };
  for (std::int32_t z = 0; z < cells[2]; ++z)
    for (std::int32_t y = 0; y < cells[1]; ++y)
      for (std::int32_t x = 0; x < cells[0]; ++x) {
        const int bits = key(x, y, z);
        bool same = bits != 0;
        for (std::int32_t nz = std::max(z - 1, 0); same && nz <= std::min(z + 1, cells[2] - 1);
             ++nz)
          for (std::int32_t ny = std::max(y - 1, 0); same && ny <= std::min(y + 1, cells[1] - 1);
               ++ny)
            for (std::int32_t nx = std::max(x - 1, 0); same && nx <= std::min(x + 1, cells[0] - 1);
                 ++nx)
              same = key(nx, ny, nz) == bits;
        if (same) at(x, y, z) |= KernelSkipGrid::kSameAround;
      }
}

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
  // With overlays each layer's bit says what a cell holds (functional mode too).
  const bool overlays = !scene.overlays.empty();
  if (functionalMode) {
    for (std::size_t i = 0; i < cellCount; ++i)
      c.visible[i] = activityVisible(i) ? (overlays ? KernelSkipGrid::kActivityVisible : 1) : 0;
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
  const Grid& marchingGrid = functionalMode ? func.current->grid : anat.volume->grid;
  if (overlays) markOverlays(c, scene, marching, marchingGrid);
  c.skip.visible = c.visible.data();
  for (int a = 0; a < 3; ++a) c.skip.cells[a] = static_cast<std::int32_t>(marching.cells[a]);
  c.skip.cellVoxels = marching.cellVoxels;
  markSameAround(c.visible, c.skip.cells, overlays ? &c.overlayMask : nullptr);
  buildCoarseSkip(c);
  c.skipMade = true;
  c.skipMode = mode;
}

}  // namespace boldray::cpu
