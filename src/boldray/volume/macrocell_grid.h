#pragma once
// Acceleration grids for empty-space skipping (the paper's future work): per macrocell of
// s³ voxels, the range of every value trilinear sampling can return inside the cell.
// They depend on the voxels only; which cells are visible under a window or a threshold is
// decided per frame from these few numbers, never by revisiting voxels.

#include <cstdint>
#include <vector>

#include "boldray/volume/volume.h"

namespace boldray {

/// Cell edges that served best here (`boldray bench`, same-run A/B). Activity cells of 2 voxels
/// rather than 4: functional and combined 512² +20–30 % (activation is sparse, and a coarse cell
/// lit by one noisy voxel makes a large region sampled), for 8× the cells (+27 MB of ranges for
/// dataset 2's 114 time points).
inline constexpr int kAnatomyCellVoxels = 8;
inline constexpr int kActivityCellVoxels = 2;

/// Per-cell value ranges of one volume (or of a difference of two).
struct MacrocellGrid {
  int cellVoxels = 8;                          ///< cell edge s, in voxels
  std::array<std::int64_t, 3> cells{0, 0, 0};  ///< cell counts per axis
  std::vector<float> minValue, maxValue;       ///< per cell, x fastest; NaN voxels ignored

  std::int64_t cellCount() const { return cells[0] * cells[1] * cells[2]; }
  std::int64_t index(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    return cx + cells[0] * (cy + cells[1] * cz);
  }
};

/// Cell c covers sample positions [c·s − 0.5, c·s + s − 0.5) per axis; its range includes every
/// voxel a trilinear sample there can touch, with one voxel to spare for rounding.
MacrocellGrid buildMacrocellGrid(const Volume& volume, int cellVoxels);

/// Ranges of (current − baseline) for two volumes on the same grid.
MacrocellGrid buildDifferenceMacrocellGrid(const Volume& current, const Volume& baseline,
                                           int cellVoxels);

}  // namespace boldray
