#pragma once
// A render-ready copy of a volume in bricks of 8³ voxels, each stored as 9³ with a one-voxel
// apron on the high side, so the 8 corners of any trilinear sample lie in one brick at fixed
// offsets (+1, +9, +81). Consecutive samples of a ray then touch a few nearby bricks instead of
// lines a whole slice apart: the gather ceiling (bench/gather_benchmark.cpp) falls from 400 to
// 90 M samples/s per core between volumes that fit the L2 cache and 256×256×128 linear ones.

#include <array>
#include <cstdint>
#include <vector>

#include "boldray/volume/volume.h"

namespace boldray {

struct BrickedVolume {
  static constexpr int kBrick = 8;   ///< voxels per brick edge
  static constexpr int kStored = 9;  ///< stored per brick edge (apron included)
  static constexpr int kBrickValues = kStored * kStored * kStored;

  std::array<std::int64_t, 3> dims{0, 0, 0};
  std::array<std::int64_t, 3> bricks{0, 0, 0};
  /// Brick after brick, x fastest inside and across bricks; empty when `compact` holds them.
  std::vector<float> values;
  /// Integer-valued volumes (most MRI: int16 or uint8 on disk, slope 1) are stored exactly as
  /// value − compactOffset in int16: half the bytes, and one 32-bit load reads a voxel with its
  /// +x neighbour, so a trilinear sample takes 4 gathers instead of 8.
  std::vector<std::int16_t> compact;
  float compactOffset = 0;

  bool isCompact() const { return !compact.empty(); }

  /// Value of voxel (i, j, k), inside the volume.
  float value(std::int64_t i, std::int64_t j, std::int64_t k) const {
    const auto at = static_cast<std::size_t>(index(i, j, k));
    return isCompact() ? float(compact[at]) + compactOffset : values[at];
  }
  /// The dims[0] values of voxel row (j, k), x fastest, into `out`.
  void row(std::int64_t j, std::int64_t k, float* out) const;

  /// Index of voxel (i, j, k) (each clamped to the volume) inside `values`.
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    const std::int64_t brick = (i / kBrick) + bricks[0] * ((j / kBrick) + bricks[1] * (k / kBrick));
    return brick * kBrickValues + (i % kBrick) + kStored * ((j % kBrick) + kStored * (k % kBrick));
  }
};

/// Copies `volume` into bricks; apron voxels repeat the volume's last voxel (clamp to edge).
/// The int16 form is chosen when it holds every voxel exactly (`allowCompact`), else float.
BrickedVolume makeBricked(const Volume& volume, bool allowCompact = true);
/// The same from 3D volume `t` of an image's raw voxels, converted a slab of slices at a time
/// (never the whole volume in float).
BrickedVolume makeBricked(const io::NiftiImage& image, std::int64_t t, bool allowCompact = true);
/// A float copy, x fastest, on `grid` (e.g. for the linear layout).
Volume linearCopy(const BrickedVolume& bricks, const Grid& grid);

}  // namespace boldray
