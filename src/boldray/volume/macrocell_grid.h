#pragma once
// Acceleration grids for empty-space skipping (the paper's future work): per macrocell of
// s³ voxels, the range of every value trilinear sampling can return inside the cell.
// They depend on the voxels only; which cells are visible under a window or a threshold is
// decided per frame from these few numbers, never by revisiting voxels.

#include <cstdint>
#include <limits>
#include <vector>

#include "boldray/volume/volume.h"

namespace boldray {

/// Cell edges that served best here (`boldray bench`, same-run A/B). Activity cells of 2 voxels
/// rather than 4: functional and combined 512² +20–30 % (activation is sparse, and a coarse cell
/// lit by one noisy voxel makes a large region sampled), for 8× the cells (+27 MB of ranges for
/// dataset 2's 114 time points).
inline constexpr int kAnatomyCellVoxels = 8;
inline constexpr int kActivityCellVoxels = 2;

/// Per-cell value ranges of one volume (or of a difference of two), NaN voxels ignored.
struct MacrocellGrid {
  int cellVoxels = 8;                          ///< cell edge s, in voxels
  std::array<std::int64_t, 3> cells{0, 0, 0};  ///< cell counts per axis
  /// Per cell, x fastest, in units of `unit`: the low end rounded down and the high end up, so a
  /// range still bounds every value it stands for. Half the bytes of two floats (dataset 2's 114
  /// activity grids: 15 MB instead of 31); ±kInfinite stand for ±infinity (an empty cell: +, −).
  std::vector<std::int16_t> lowUnits, highUnits;
  /// A power of two (so that units convert exactly) that keeps the largest finite |value| below
  /// kInfinite units.
  float unit = 1;
  static constexpr int kInfinite = 32767;

  float low(std::size_t cell) const { return fromUnits(lowUnits[cell]); }
  float high(std::size_t cell) const { return fromUnits(highUnits[cell]); }
  /// Stores the ranges `low[c]`..`high[c]` (one per cell), choosing `unit` for them.
  void setRanges(const std::vector<float>& low, const std::vector<float>& high);

  std::int64_t cellCount() const { return cells[0] * cells[1] * cells[2]; }
  std::int64_t index(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    return cx + cells[0] * (cy + cells[1] * cz);
  }

 private:
  float fromUnits(std::int16_t u) const {
    if (u == kInfinite) return std::numeric_limits<float>::infinity();
    if (u == -kInfinite) return -std::numeric_limits<float>::infinity();
    return float(u) * unit;
  }
};

/// Cell c covers sample positions [c·s − 0.5, c·s + s − 0.5) per axis; its range includes every
/// voxel a trilinear sample there can touch, with one voxel to spare for rounding.
MacrocellGrid buildMacrocellGrid(const Volume& volume, int cellVoxels);

/// Ranges of (current − baseline) for two volumes on the same grid.
MacrocellGrid buildDifferenceMacrocellGrid(const Volume& current, const Volume& baseline,
                                           int cellVoxels);

}  // namespace boldray
