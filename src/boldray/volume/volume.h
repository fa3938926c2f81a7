#pragma once
// Voxel data placed in the world. A Volume knows nothing of colour or cameras (OSPRay's split
// between Volume and VolumetricModel): appearance/ pairs it with a window and a colour map.

#include <array>
#include <cmath>
#include <cstdint>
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
};

/// A 3D scalar volume in float (scaled values, NaN = no data), x fastest.
struct Volume {
  Grid grid;
  std::vector<float> voxels;

  float at(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return voxels[static_cast<std::size_t>(i + grid.dims[0] * (j + grid.dims[1] * k))];
  }
};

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
std::array<Volume, 3> loadColourChannels(const std::string& path, const Grid& grid,
                                         const io::ReadOptions& options = {});

/// Loads a 3D structural volume (the first volume of a 4D file, with a warning).
/// `header`, when given, receives the file's header (for cal_min/cal_max and `info`).
Volume loadStructuralVolume(const std::string& path, Warnings& warnings,
                            const io::ReadOptions& options = {}, io::NiftiHeader* header = nullptr);

}  // namespace boldray
