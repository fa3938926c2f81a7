#pragma once
// The two NIfTI spatial transforms as matrices, and back: qform (quaternion + offsets + qfac)
// and sform (three rows). Which one a volume uses is decided in volume/world_transform.h.

#include <optional>

#include "boldray/io/nifti_header.h"
#include "boldray/util/math.h"

namespace boldray::io {

/// The qform's `worldFromVoxel`, in header units; empty when the quaternion is invalid
/// (b² + c² + d² > 1 beyond rounding, or not finite).
std::optional<Mat4> qformWorldFromVoxel(const NiftiHeader& header);

/// The sform's `worldFromVoxel`, in header units, as stored (may be singular or non-finite).
Mat4 sformWorldFromVoxel(const NiftiHeader& header);

/// Quaternion parameters that encode the rotation part of `worldFromVoxel`.
struct QformParams {
  std::array<double, 3> quatern{};  ///< b, c, d
  std::array<double, 3> qoffset{};  ///< translation
  std::array<double, 3> spacing{};  ///< column lengths (pixdim[1..3])
  double qfac = 1;                  ///< -1 for a left-handed matrix
};

/// Inverse of `qformWorldFromVoxel` for a matrix whose columns are orthogonal
/// (nifti_mat44_to_quatern without its polar decomposition).
QformParams qformFromWorldFromVoxel(const Mat4& worldFromVoxel);

}  // namespace boldray::io
