#include "boldray/volume/bricked_volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace boldray {
namespace {

/// The offset that puts every voxel of `volume` into int16 exactly, or nothing when some voxel
/// is NaN, not an integer, or the range is wider than 65535.
std::optional<float> compactOffsetOf(const Volume& volume) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (const float v : volume.voxels) {
    // 2^24: beyond it floats are not every integer, so v − offset could round.
    if (!(std::abs(v) < 16777216.0f) || v != std::nearbyint(v)) return std::nullopt;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (volume.voxels.empty() || hi - lo > 65535.0f) return std::nullopt;
  // Keep the values themselves when they fit (offset 0), else centre the range.
  if (lo >= -32768.0f && hi <= 32767.0f) return 0.0f;
  return lo + 32768.0f;
}

template <typename T, typename Convert>
void fillBricks(const Volume& volume, const BrickedVolume& b, std::vector<T>& out,
                Convert&& convert) {
  constexpr int B = BrickedVolume::kBrick, S = BrickedVolume::kStored;
  out.resize(static_cast<std::size_t>(b.bricks[0] * b.bricks[1] * b.bricks[2] *
                                      BrickedVolume::kBrickValues));
  std::size_t i = 0;
  for (std::int64_t bz = 0; bz < b.bricks[2]; ++bz)
    for (std::int64_t by = 0; by < b.bricks[1]; ++by)
      for (std::int64_t bx = 0; bx < b.bricks[0]; ++bx)
        for (int z = 0; z < S; ++z)
          for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x)
              out[i++] = convert(volume.at(std::min(bx * B + x, b.dims[0] - 1),
                                           std::min(by * B + y, b.dims[1] - 1),
                                           std::min(bz * B + z, b.dims[2] - 1)));
}

}  // namespace

BrickedVolume makeBricked(const Volume& volume, bool allowCompact) {
  constexpr int B = BrickedVolume::kBrick;
  BrickedVolume b;
  b.dims = volume.grid.dims;
  for (int a = 0; a < 3; ++a) b.bricks[a] = (b.dims[a] + B - 1) / B;
  const std::optional<float> offset = allowCompact ? compactOffsetOf(volume) : std::nullopt;
  if (offset) {
    b.compactOffset = *offset;
    fillBricks(volume, b, b.compact,
               [o = *offset](float v) { return static_cast<std::int16_t>(v - o); });
  } else {
    fillBricks(volume, b, b.values, [](float v) { return v; });
  }
  return b;
}

}  // namespace boldray
