#include "boldray/volume/bricked_volume.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace boldray {
namespace {

/// Writes slice z of a volume (dims[0]·dims[1] values, x fastest) to `out`: the volume is read a
/// slab at a time, so a file's voxels need never be held in float as a whole.
using SliceReader = std::function<void(std::int64_t z, float* out)>;

/// The offset that puts every voxel into int16 exactly, or nothing when some voxel is NaN, not
/// an integer, or the range is wider than 65535.
std::optional<float> compactOffsetOf(const std::array<std::int64_t, 3>& dims,
                                     const SliceReader& read) {
  struct SliceRange {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    bool integers = true;
  };
  const auto sliceSize = static_cast<std::size_t>(dims[0] * dims[1]);
  std::vector<SliceRange> slices(static_cast<std::size_t>(dims[2]));
  parallel::forEach(std::int64_t{0}, dims[2], [&](std::int64_t z) {
    std::vector<float> slice(sliceSize);
    read(z, slice.data());
    SliceRange& r = slices[static_cast<std::size_t>(z)];
    for (const float v : slice) {
      // 2^24: beyond it floats are not every integer, so v − offset could round.
      if (!(std::abs(v) < 16777216.0f) || v != std::nearbyint(v)) {
        r.integers = false;
        return;
      }
      r.lo = std::min(r.lo, v);
      r.hi = std::max(r.hi, v);
    }
  });
  SliceRange all;
  for (const SliceRange& r : slices) {
    if (!r.integers) return std::nullopt;
    all.lo = std::min(all.lo, r.lo);
    all.hi = std::max(all.hi, r.hi);
  }
  if (slices.empty() || sliceSize == 0 || all.hi - all.lo > 65535.0f) return std::nullopt;
  // Keep the values themselves when they fit (offset 0), else centre the range.
  if (all.lo >= -32768.0f && all.hi <= 32767.0f) return 0.0f;
  return all.lo + 32768.0f;
}

template <typename T, typename Convert>
void fillBricks(const SliceReader& read, const BrickedVolume& b, std::vector<T>& out,
                Convert&& convert) {
  constexpr int B = BrickedVolume::kBrick, S = BrickedVolume::kStored;
  const auto& d = b.dims;
  const std::int64_t sliceSize = d[0] * d[1];
  const std::int64_t rowValues = b.bricks[0] * b.bricks[1] * BrickedVolume::kBrickValues;
  out.resize(static_cast<std::size_t>(rowValues * b.bricks[2]));
  // One row of bricks (fixed bz) at a time, from the 9 slices it covers; rows in parallel, each
  // filling its own part of `out`.
  parallel::forEach(std::int64_t{0}, b.bricks[2], [&](std::int64_t bz) {
    std::vector<float> slab(static_cast<std::size_t>(S * sliceSize));
    for (int z = 0; z < S; ++z) read(std::min(bz * B + z, d[2] - 1), slab.data() + z * sliceSize);
    auto i = static_cast<std::size_t>(bz * rowValues);
    for (std::int64_t by = 0; by < b.bricks[1]; ++by)
      for (std::int64_t bx = 0; bx < b.bricks[0]; ++bx)
        for (int z = 0; z < S; ++z)
          for (int y = 0; y < S; ++y) {
            const float* row = slab.data() + z * sliceSize + std::min(by * B + y, d[1] - 1) * d[0];
            for (int x = 0; x < S; ++x) out[i++] = convert(row[std::min(bx * B + x, d[0] - 1)]);
          }
  });
}

/// `knownOffset`: the int16 offset when the file's datatype already says every voxel fits.
BrickedVolume bricksFrom(const std::array<std::int64_t, 3>& dims, const SliceReader& read,
                         bool allowCompact, std::optional<float> knownOffset = std::nullopt) {
  constexpr int B = BrickedVolume::kBrick;
  BrickedVolume b;
  b.dims = dims;
  for (int a = 0; a < 3; ++a) b.bricks[a] = (b.dims[a] + B - 1) / B;
  const std::optional<float> offset =
      !allowCompact ? std::nullopt : (knownOffset ? knownOffset : compactOffsetOf(dims, read));
  if (offset) {
    b.compactOffset = *offset;
    fillBricks(read, b, b.compact,
               [o = *offset](float v) { return static_cast<std::int16_t>(v - o); });
  } else {
    fillBricks(read, b, b.values, [](float v) { return v; });
  }
  return b;
}

}  // namespace

BrickedVolume makeBricked(const Volume& volume, bool allowCompact) {
  const auto& d = volume.grid.dims;
  const std::int64_t sliceSize = d[0] * d[1];
  return bricksFrom(
      d,
      [&](std::int64_t z, float* out) {
        if (!volume.isBricked()) {
          std::copy_n(volume.voxels.data() + z * sliceSize, sliceSize, out);
          return;
        }
        for (std::int64_t j = 0; j < d[1]; ++j, out += d[0]) volume.bricked->row(j, z, out);
      },
      allowCompact);
}

BrickedVolume makeBricked(const io::NiftiImage& image, std::int64_t t, bool allowCompact) {
  const io::NiftiHeader& h = image.header();
  const std::array<std::int64_t, 3> dims{h.dim[1], h.dim[2], h.dim[3]};
  const auto sliceBytes =
      static_cast<std::size_t>(dims[0] * dims[1] * io::bytesPerVoxel(h.datatype));
  const std::span<const std::uint8_t> bytes = image.volumeBytes(t);
  // Unscaled 8- and 16-bit signed voxels fit int16 as they are: no pass to find out.
  const bool fitsAsIs = !h.scalingApplies() && io::dataTypeInfo(h.datatype).fitsInt16;
  return bricksFrom(
      dims,
      [&](std::int64_t z, float* out) {
        io::convertToFloat(h, bytes.subspan(static_cast<std::size_t>(z) * sliceBytes, sliceBytes),
                           out);
      },
      allowCompact, fitsAsIs ? std::optional<float>(0.0f) : std::nullopt);
}

void BrickedVolume::row(std::int64_t j, std::int64_t k, float* out) const {
  // Brick by brick along x: each holds the row's next kBrick values contiguously.
  const std::int64_t inBrick = kStored * ((j % kBrick) + kStored * (k % kBrick));
  const std::int64_t firstBrick = bricks[0] * ((j / kBrick) + bricks[1] * (k / kBrick));
  for (std::int64_t bx = 0; bx < bricks[0]; ++bx) {
    const auto at = static_cast<std::size_t>((firstBrick + bx) * kBrickValues + inBrick);
    const std::int64_t n = std::min<std::int64_t>(kBrick, dims[0] - bx * kBrick);
    for (std::int64_t x = 0; x < n; ++x)
      *out++ = isCompact() ? float(compact[at + x]) + compactOffset : values[at + x];
  }
}

Volume linearCopy(const BrickedVolume& bricks, const Grid& grid) {
  Volume v;
  v.grid = grid;
  v.voxels.resize(static_cast<std::size_t>(grid.voxelCount()));
  float* out = v.voxels.data();
  for (std::int64_t k = 0; k < bricks.dims[2]; ++k)
    for (std::int64_t j = 0; j < bricks.dims[1]; ++j, out += bricks.dims[0]) bricks.row(j, k, out);
  return v;
}

}  // namespace boldray
