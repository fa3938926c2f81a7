#pragma once
// Voxel data placed in the world. A Volume knows nothing of colour or cameras (OSPRay's split
// between Volume and VolumetricModel): appearance/ pairs it with a window and a colour map.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boldray/io/nifti_reader.h"
#include "boldray/util/math.h"
#include "boldray/volume/world_transform.h"

namespace boldray {

/// The voxel lattice of a volume and where it sits in world space.
struct Grid {
  std::array<std::int64_t, 3> dims{1, 1, 1};
  Mat4 worldFromVoxel = Mat4::identity();
  Mat4 voxelFromWorld = Mat4::identity();
  TransformSource source = TransformSource::Pixdim;
  int transformCode = 0;  ///< the NIfTI xform code behind `worldFromVoxel`

  /// Builds a grid; throws when `worldFromVoxel` is not invertible.
  static Grid make(std::array<std::int64_t, 3> dims, const Mat4& worldFromVoxel,
                   TransformSource source = TransformSource::Sform, int code = 0);

  std::int64_t voxelCount() const { return dims[0] * dims[1] * dims[2]; }
  /// Voxel spacing along each voxel axis, in mm (column lengths of `worldFromVoxel`).
  Vec3 spacingMm() const;
  /// Smallest voxel spacing, in mm.
  double minSpacingMm() const;
  /// The world-space corners of the voxel box [-0.5, n-0.5]³.
  std::array<Vec3, 8> cornersWorld() const;
  /// Centre of the voxel box, in world mm.
  Vec3 centreWorld() const;
  /// The same lattice placed in the same place: equal dims, and `worldFromVoxel` entries within
  /// `toleranceMm` (a header's float rounding).
  bool matches(const Grid& other, double toleranceMm = 1e-3) const {
    return dims == other.dims &&
           maxAbsDifference(worldFromVoxel, other.worldFromVoxel) <= toleranceMm;
  }
};

struct BrickedVolume;

/// A 3D scalar volume (scaled values, NaN = no data), held in one of two ways: float voxels,
/// x fastest; or, for a loaded anatomy, only the bricks the fast renderer samples
/// (`bricked`, int16 when exact), so that the largest volume is not held twice. Read it with
/// `at` or `forEachVoxelValue`, which serve both; `voxels` is empty when `bricked` is set.
struct Volume {
  Grid grid;
  std::vector<float> voxels;
  std::shared_ptr<const BrickedVolume> bricked;

  bool isBricked() const { return bricked != nullptr; }
  /// Bricked only: the d[0] values of row (j, k) into `out`.
  void brickedRow(std::int64_t j, std::int64_t k, float* out) const;
  float at(std::int64_t i, std::int64_t j, std::int64_t k) const {
    if (bricked) return brickedAt(i, j, k);
    return voxels[static_cast<std::size_t>(i + grid.dims[0] * (j + grid.dims[1] * k))];
  }

 private:
  float brickedAt(std::int64_t i, std::int64_t j, std::int64_t k) const;
};

/// Calls `f(value)` for every voxel of `volume`, x fastest, whichever way it is held.
template <typename F>
void forEachVoxelValue(const Volume& volume, F&& f) {
  if (!volume.isBricked()) {
    for (const float v : volume.voxels) f(v);
    return;
  }
  const auto& d = volume.grid.dims;
  std::vector<float> row(static_cast<std::size_t>(d[0]));
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j) {
      volume.brickedRow(j, k, row.data());
      for (const float v : row) f(v);
    }
}

/// Trilinear interpolation at `posVoxel` (0-based voxel centres). Inside the voxel box
/// [-0.5, n-0.5]³ the edge voxels extend to the box faces (clamp to edge); outside it returns
/// false ("no data"). Written for clarity: the reference path.
bool sampleTrilinear(const Volume& volume, Vec3 posVoxel, double& value);

/// Grid of a NIfTI header: dims and the chosen transform (warnings appended).
Grid gridFromHeader(const io::NiftiHeader& header, std::string_view fileName, Warnings& warnings);

/// Converts 3D volume `t` of an image to a float Volume on `grid`.
Volume volumeFromImage(const io::NiftiImage& image, std::int64_t t, const Grid& grid);

/// True for RGB24/RGBA32 images, whose colour `loadColourChannels` reads.
bool isColourImage(const io::NiftiHeader& header);

/// The red, green and blue channels (0–255) of the first volume of an RGB file, on `grid`.
std::array<Volume, 3> loadColourChannels(const io::NiftiSource& source, const Grid& grid,
                                         const io::ReadOptions& options = {});

/// How `loadStructuralVolume` holds the voxels.
enum class VolumeStorage {
  Float,    ///< float voxels, x fastest
  Bricked,  ///< bricks only (Volume::bricked), made slab by slab from the file's voxels
};

/// Loads a 3D structural volume (the first volume of a 4D file, with a warning).
/// `header`, when given, receives the file's header (for cal_min/cal_max and `info`).
Volume loadStructuralVolume(const io::NiftiSource& source, Warnings& warnings,
                            const io::ReadOptions& options = {}, io::NiftiHeader* header = nullptr,
                            VolumeStorage storage = VolumeStorage::Float);

}  // namespace boldray
