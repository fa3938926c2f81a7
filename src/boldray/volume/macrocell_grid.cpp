#include "boldray/volume/macrocell_grid.h"

#include "boldray/volume/bricked_volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace boldray {
namespace {

/// `rowAt(row, buffer)` gives the d[0] values of voxel row `row` (y + d[1]·z), x fastest: a
/// pointer into the volume, or to `buffer` filled with them.
template <typename RowAt>
MacrocellGrid buildGrid(const Grid& grid, int s, RowAt&& rowAt) {
  MacrocellGrid g;
  g.cellVoxels = s;
  for (int a = 0; a < 3; ++a) g.cells[a] = (grid.dims[a] + s - 1) / s;
  const auto& d = grid.dims;
  const auto& c = g.cells;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Samples in cell c (positions [c·s − 0.5, c·s + s − 0.5)) touch voxels [c·s − 1, c·s + s].
  // That footprint covers positions [c·s − 1, c·s + s): a sample misplaced by rounding (far
  // less than half a voxel) is still inside it. Min/max over it, one axis at a time.
  auto footprint = [s](std::int64_t cell, std::int64_t n, std::int64_t& lo, std::int64_t& hi) {
    lo = std::max<std::int64_t>(0, cell * s - 1);
    hi = std::min<std::int64_t>(n - 1, cell * s + s);
  };
  // The passes' buffers are the thread's own, reused: a load builds a grid per time point on
  // every core, and fresh buffers each time cost more in page faults than the passes.
  thread_local std::vector<float> minX, maxX, minY, maxY;
  // Pass x: per row, per x cell; rows in parallel blocks for a large volume (an anatomy), on
  // this thread for a small one (a time point, built on every core already).
  minX.assign(static_cast<std::size_t>(c[0] * d[1] * d[2]), kInf);
  maxX.assign(minX.size(), -kInf);
  // This thread's buffers by address: in a worker, `minX` would name the worker's own.
  float* const lowX = minX.data();
  float* const highX = maxX.data();
  const auto rowsX = [&](std::int64_t firstRow, std::int64_t endRow) {
    std::vector<float> buffer(static_cast<std::size_t>(d[0]));
    for (std::int64_t row = firstRow; row < endRow; ++row) {
      const float* values = rowAt(row, buffer.data());
      for (std::int64_t cx = 0; cx < c[0]; ++cx) {
        std::int64_t lo, hi;
        footprint(cx, d[0], lo, hi);
        float mn = kInf, mx = -kInf;
        for (std::int64_t i = lo; i <= hi; ++i) {  // branch-free: minss/maxss
          const float v = values[i];
          mn = v < mn ? v : mn;  // a NaN ("no data") compares false: it widens nothing
          mx = v > mx ? v : mx;
        }
        lowX[cx + c[0] * row] = mn;
        highX[cx + c[0] * row] = mx;
      }
    }
  };
  const std::int64_t rows = d[1] * d[2];
  if (grid.voxelCount() < (std::int64_t{4} << 20)) {
    rowsX(0, rows);
  } else {
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::int64_t>(0, rows, 256),
          [&](const tbb::blocked_range<std::int64_t>& r) { rowsX(r.begin(), r.end()); });
    });
  }
  // Pass y: per (x cell, z), per y cell.
  minY.assign(static_cast<std::size_t>(c[0] * c[1] * d[2]), kInf);
  maxY.assign(minY.size(), -kInf);
  for (std::int64_t z = 0; z < d[2]; ++z)
    for (std::int64_t cy = 0; cy < c[1]; ++cy) {
      std::int64_t lo, hi;
      footprint(cy, d[1], lo, hi);
      for (std::int64_t y = lo; y <= hi; ++y)
        for (std::int64_t cx = 0; cx < c[0]; ++cx) {
          const auto from = static_cast<std::size_t>(cx + c[0] * (y + d[1] * z));
          const auto to = static_cast<std::size_t>(cx + c[0] * (cy + c[1] * z));
          minY[to] = std::min(minY[to], minX[from]);
          maxY[to] = std::max(maxY[to], maxX[from]);
        }
    }
  // Pass z.
  std::vector<float> minValue(static_cast<std::size_t>(g.cellCount()), kInf);
  std::vector<float> maxValue(minValue.size(), -kInf);
  for (std::int64_t cz = 0; cz < c[2]; ++cz) {
    std::int64_t lo, hi;
    footprint(cz, d[2], lo, hi);
    for (std::int64_t z = lo; z <= hi; ++z)
      for (std::int64_t cxy = 0; cxy < c[0] * c[1]; ++cxy) {
        const auto from = static_cast<std::size_t>(cxy + c[0] * c[1] * z);
        const auto to = static_cast<std::size_t>(cxy + c[0] * c[1] * cz);
        minValue[to] = std::min(minValue[to], minY[from]);
        maxValue[to] = std::max(maxValue[to], maxY[from]);
      }
  }
  g.setRanges(minValue, maxValue);
  return g;
}

}  // namespace

void MacrocellGrid::setRanges(const std::vector<float>& low, const std::vector<float>& high) {
  float largest = 0;
  for (const std::vector<float>* values : {&low, &high})
    for (float v : *values)
      if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  // The smallest power of two that keeps `largest` within kInfinite − 1 units.
  int exponent = 0;
  std::frexp(largest / float(kInfinite - 1), &exponent);
  unit = std::ldexp(1.0f, std::max(exponent, -100));
  // Exact: scaling by a power of two only moves the exponent, so floor and ceil see the value.
  const float perUnit = 1.0f / unit;
  // Finite values are within ±(kInfinite − 1) units, so clamping to ±kInfinite only maps
  // ±infinity to ±kInfinite; floor and ceil then come from truncation, without libm calls, in
  // loops the compiler vectorizes (a load builds one grid per time point).
  constexpr float kLimit = float(kInfinite);
  lowUnits.resize(low.size());
  highUnits.resize(high.size());
  for (std::size_t c = 0; c < low.size(); ++c) {
    const float u = std::clamp(low[c] * perUnit, -kLimit, kLimit);
    const auto t = static_cast<std::int32_t>(u);
    lowUnits[c] = static_cast<std::int16_t>(t - (u < float(t)));  // floor
  }
  for (std::size_t c = 0; c < high.size(); ++c) {
    const float u = std::clamp(high[c] * perUnit, -kLimit, kLimit);
    const auto t = static_cast<std::int32_t>(u);
    highUnits[c] = static_cast<std::int16_t>(t + (u > float(t)));  // ceil
  }
}

MacrocellGrid buildMacrocellGrid(const Volume& volume, int cellVoxels) {
  const auto& d = volume.grid.dims;
  return buildGrid(volume.grid, cellVoxels, [&](std::int64_t row, float* buffer) {
    if (!volume.isBricked()) return volume.voxels.data() + row * d[0];
    volume.bricked->row(row % d[1], row / d[1], buffer);
    return static_cast<const float*>(buffer);
  });
}

MacrocellGrid buildDifferenceMacrocellGrid(const Volume& current, const Volume& baseline,
                                           int cellVoxels) {
  const auto& d = current.grid.dims;
  return buildGrid(current.grid, cellVoxels, [&](std::int64_t row, float* buffer) {
    for (std::int64_t i = 0; i < d[0]; ++i) {
      const auto at = static_cast<std::size_t>(i + d[0] * row);
      buffer[i] = current.voxels[at] - baseline.voxels[at];
    }
    return static_cast<const float*>(buffer);
  });
}

}  // namespace boldray
