// The fast renderer's skip grid: which cells of the marching grid can show, from the per-cell
// value ranges against the window and the thresholds, at two levels.

#include "boldray/backends/cpu/fast_renderer_parts.h"

#include <algorithm>
#include <cmath>

namespace boldray::cpu {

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

}  // namespace boldray::cpu
