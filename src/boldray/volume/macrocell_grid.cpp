#include "boldray/volume/macrocell_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace boldray {
namespace {

std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

template <typename ValueAt>
MacrocellGrid buildGrid(const Grid& grid, int s, ValueAt&& valueAt) {
  MacrocellGrid g;
  g.cellVoxels = s;
  for (int a = 0; a < 3; ++a) g.cells[a] = (grid.dims[a] + s - 1) / s;
  const auto n = static_cast<std::size_t>(g.cellCount());
  g.minValue.assign(n, std::numeric_limits<float>::infinity());
  g.maxValue.assign(n, -std::numeric_limits<float>::infinity());
  // Samples in cell c touch voxels [c·s − 1, c·s + s]; one more on each side absorbs rounding.
  // So voxel v widens cells ceil((v − s − 1)/s) = floor((v − 2)/s) .. floor((v + 2)/s).
  auto cellRange = [s](std::int64_t v, std::int64_t cells, std::int64_t& lo, std::int64_t& hi) {
    lo = std::max<std::int64_t>(0, floorDiv(v - 2, s));
    hi = std::min<std::int64_t>(cells - 1, floorDiv(v + 2, s));
  };
  const auto& d = grid.dims;
  for (std::int64_t k = 0; k < d[2]; ++k) {
    std::int64_t z0, z1;
    cellRange(k, g.cells[2], z0, z1);
    for (std::int64_t j = 0; j < d[1]; ++j) {
      std::int64_t y0, y1;
      cellRange(j, g.cells[1], y0, y1);
      for (std::int64_t i = 0; i < d[0]; ++i) {
        const float v = valueAt(static_cast<std::size_t>(i + d[0] * (j + d[1] * k)));
        if (std::isnan(v)) continue;
        std::int64_t x0, x1;
        cellRange(i, g.cells[0], x0, x1);
        for (std::int64_t cz = z0; cz <= z1; ++cz)
          for (std::int64_t cy = y0; cy <= y1; ++cy)
            for (std::int64_t cx = x0; cx <= x1; ++cx) {
              const auto c = static_cast<std::size_t>(g.index(cx, cy, cz));
              g.minValue[c] = std::min(g.minValue[c], v);
              g.maxValue[c] = std::max(g.maxValue[c], v);
            }
      }
    }
  }
  return g;
}

}  // namespace

MacrocellGrid buildMacrocellGrid(const Volume& volume, int cellVoxels) {
  return buildGrid(volume.grid, cellVoxels, [&](std::size_t i) { return volume.voxels[i]; });
}

MacrocellGrid buildDifferenceMacrocellGrid(const Volume& current, const Volume& baseline,
                                           int cellVoxels) {
  return buildGrid(current.grid, cellVoxels,
                   [&](std::size_t i) { return current.voxels[i] - baseline.voxels[i]; });
}

}  // namespace boldray
