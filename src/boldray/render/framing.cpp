#include "boldray/render/framing.h"

#include <algorithm>

namespace boldray {
namespace {

/// World position of voxel-space point (x, y, z) of cell corners: cell c spans voxel positions
/// [c·s − 0.5, (c + 1)·s − 0.5], cut to the grid's box.
Vec3 cellCornerWorld(const Grid& grid, const MacrocellGrid& cells, std::int64_t x, std::int64_t y,
                     std::int64_t z) {
  const std::int64_t at[3] = {x, y, z};
  Vec3 posVoxel;
  for (int a = 0; a < 3; ++a)
    posVoxel[a] = std::min(static_cast<double>(at[a] * cells.cellVoxels) - 0.5,
                           static_cast<double>(grid.dims[a]) - 0.5);
  return grid.worldFromVoxel.transformPoint(posVoxel);
}

}  // namespace

SphereWorld visibleSphereWorld(const Grid& grid, const MacrocellGrid& cells, const Window& window) {
  std::vector<std::array<std::int64_t, 3>> visible;
  std::array<std::int64_t, 3> lo{cells.cells[0], cells.cells[1], cells.cells[2]}, hi{-1, -1, -1};
  for (std::int64_t z = 0; z < cells.cells[2]; ++z)
    for (std::int64_t y = 0; y < cells.cells[1]; ++y)
      for (std::int64_t x = 0; x < cells.cells[0]; ++x) {
        const auto i = static_cast<std::size_t>(cells.index(x, y, z));
        if (!(cells.high(i) >= window.min && cells.low(i) <= window.max)) continue;
        visible.push_back({x, y, z});
        for (int a = 0; a < 3; ++a)
          lo[a] = std::min(lo[a], visible.back()[a]), hi[a] = std::max(hi[a], visible.back()[a]);
      }
  SphereWorld sphere;
  if (visible.empty()) {
    sphere.centreWorld = grid.centreWorld();
    for (const Vec3& c : grid.cornersWorld())
      sphere.radiusMm = std::max(sphere.radiusMm, length(c - sphere.centreWorld));
    return sphere;
  }
  sphere.centreWorld = (cellCornerWorld(grid, cells, lo[0], lo[1], lo[2]) +
                        cellCornerWorld(grid, cells, hi[0] + 1, hi[1] + 1, hi[2] + 1)) *
                       0.5;
  for (const auto& c : visible)
    for (int corner = 0; corner < 8; ++corner)
      sphere.radiusMm =
          std::max(sphere.radiusMm,
                   length(cellCornerWorld(grid, cells, c[0] + (corner & 1),
                                          c[1] + (corner >> 1 & 1), c[2] + (corner >> 2 & 1)) -
                          sphere.centreWorld));
  return sphere;
}

}  // namespace boldray
