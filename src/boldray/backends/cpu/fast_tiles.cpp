// The fast renderer's tile planning: which tiles a frame must cast (the rest are background, or
// last frame's pixels in incremental playback), and the box each tile's rays march through.

#include "boldray/backends/cpu/fast_renderer_parts.h"

#include <algorithm>
#include <cmath>

namespace boldray::cpu {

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

std::vector<CellBox> tilesMeetingActivity(const std::vector<std::uint8_t>& before,
                                          const std::vector<std::uint8_t>& after,
                                          const KernelSkipGrid& skip, bool functionalMode,
                                          const Grid& grid, const CameraFrame& view) {
  std::vector<CellBox> tiles = noTiles(view);
  // Functional mode marks the activity's cells 1, unless layers share the grid (overlays).
  const std::uint8_t bit =
      functionalMode && !skip.activityMarked ? 1 : KernelSkipGrid::kActivityVisible;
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

std::vector<CellBox> tilesReached(const std::vector<CellBox>& boxes, const KernelSkipGrid& skip,
                                  const Grid& grid, const CameraFrame& view) {
  std::vector<CellBox> tiles = noTiles(view);
  for (const auto& box : boxes)
    if (!markTilesUnder(box, skip, grid, view, tiles)) return {};
  return tiles;
}

void fillBackground(const RenderParams& params, Frame& frame, int x0, int y0, int x1, int y1) {
  for (int y = y0; y < std::min(y1, frame.height); ++y)
    for (int x = x0; x < std::min(x1, frame.width); ++x) {
      float* p = frame.pixel(x, y);
      p[0] = params.background.r, p[1] = params.background.g, p[2] = params.background.b, p[3] = 0;
    }
}

void copyTile(const std::vector<float>& from, std::vector<float>& to, int width, int x0, int y0,
              int x1, int y1) {
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = (std::size_t(y) * width + x0) * 4;
    std::copy(from.begin() + row, from.begin() + row + std::size_t(x1 - x0) * 4, to.begin() + row);
  }
}

}  // namespace boldray::cpu
