#include "boldray/volume/macrocell_grid.h"
#include "boldray/util/parallel.h"

#include "boldray/volume/bricked_volume.h"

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
  // less than half a voxel) is still inside it. Min/max over it, one axis at a time: z and y
  // first, element-wise over whole rows (x contiguous, so the compiler vectorizes them), then
  // x over rows already reduced by about s² (a load builds one grid per time point).
  // std::min(m, v) and std::max(m, v) keep m when v is NaN ("no data" widens nothing).
  auto footprint = [s](std::int64_t cell, std::int64_t n, std::int64_t& lo, std::int64_t& hi) {
    lo = std::max<std::int64_t>(0, cell * s - 1);
    hi = std::min<std::int64_t>(n - 1, cell * s + s);
  };
  const auto widen = [](float* low, float* high, const float* lowFrom, const float* highFrom,
                        std::int64_t n) {
    for (std::int64_t x = 0; x < n; ++x) {
      low[x] = std::min(low[x], lowFrom[x]);
      high[x] = std::max(high[x], highFrom[x]);
    }
  };
  // The passes' buffers are the thread's own, reused: a load builds a grid per time point on
  // every core, and fresh buffers each time cost more in page faults than the passes.
  thread_local std::vector<float> minZ, maxZ, minY, maxY;
  // Pass z: per (y, z cell), rows of d[0]; z cells in parallel for a large volume (an
  // anatomy), on this thread for a small one (a time point, built on every core already).
  minZ.assign(static_cast<std::size_t>(d[0] * d[1] * c[2]), kInf);
  maxZ.assign(minZ.size(), -kInf);
  // This thread's buffers by address: in a worker, `minZ` would name the worker's own.
  float* const lowZ = minZ.data();
  float* const highZ = maxZ.data();
  const auto slabsZ = [&](std::int64_t firstCell, std::int64_t endCell) {
    std::vector<float> buffer(static_cast<std::size_t>(d[0]));
    for (std::int64_t cz = firstCell; cz < endCell; ++cz) {
      std::int64_t lo, hi;
      footprint(cz, d[2], lo, hi);
      for (std::int64_t y = 0; y < d[1]; ++y) {  // z inside: the output row stays in cache
        const std::int64_t to = d[0] * (y + d[1] * cz);
        for (std::int64_t z = lo; z <= hi; ++z) {
          const float* values = rowAt(y + d[1] * z, buffer.data());
          widen(lowZ + to, highZ + to, values, values, d[0]);
        }
      }
    }
  };
  if (grid.voxelCount() < (std::int64_t{4} << 20)) {
    slabsZ(0, c[2]);
  } else {
    parallel::isolate([&] {
      parallel::forRanges(std::int64_t{0}, c[2], std::int64_t{1},
                          [&](std::int64_t b, std::int64_t e) { slabsZ(b, e); });
    });
  }
  // Pass y: per (y cell, z cell), rows of d[0].
  minY.assign(static_cast<std::size_t>(d[0] * c[1] * c[2]), kInf);
  maxY.assign(minY.size(), -kInf);
  for (std::int64_t cz = 0; cz < c[2]; ++cz)
    for (std::int64_t cy = 0; cy < c[1]; ++cy) {
      std::int64_t lo, hi;
      footprint(cy, d[1], lo, hi);
      const std::int64_t to = d[0] * (cy + c[1] * cz);
      for (std::int64_t y = lo; y <= hi; ++y) {
        const std::int64_t from = d[0] * (y + d[1] * cz);
        widen(minY.data() + to, maxY.data() + to, minZ.data() + from, maxZ.data() + from, d[0]);
      }
    }
  // Pass x.
  std::vector<float> minValue(static_cast<std::size_t>(g.cellCount()), kInf);
  std::vector<float> maxValue(minValue.size(), -kInf);
  for (std::int64_t row = 0; row < c[1] * c[2]; ++row)
    for (std::int64_t cx = 0; cx < c[0]; ++cx) {
      std::int64_t lo, hi;
      footprint(cx, d[0], lo, hi);
      float mn = kInf, mx = -kInf;
      for (std::int64_t x = lo; x <= hi; ++x) {
        mn = std::min(mn, minY[static_cast<std::size_t>(x + d[0] * row)]);
        mx = std::max(mx, maxY[static_cast<std::size_t>(x + d[0] * row)]);
      }
      minValue[static_cast<std::size_t>(cx + c[0] * row)] = mn;
      maxValue[static_cast<std::size_t>(cx + c[0] * row)] = mx;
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
