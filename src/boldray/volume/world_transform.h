#pragma once
// Where a volume sits in the world: the choice of `worldFromVoxel` from a NIfTI header
// (sform → qform → pixdim, as nibabel and FSL choose), orientation letters, and the paper's
// "fit" alignment for files without usable orientation.

#include <array>
#include <string>

#include "boldray/io/nifti_header.h"
#include "boldray/util/error.h"
#include "boldray/util/math.h"

namespace boldray {

/// Which header fields a `worldFromVoxel` came from.
enum class TransformSource { Sform, Qform, Pixdim, Fit };
std::string_view transformSourceName(TransformSource source);

/// A chosen transform, in millimetres of RAS+ world space.
struct WorldTransform {
  Mat4 worldFromVoxel = Mat4::identity();
  TransformSource source = TransformSource::Pixdim;
  int code = 0;  ///< the sform or qform code that was used (0 for pixdim)
};

/// Chooses `worldFromVoxel` for a header: the sform when sform_code > 0 and the matrix is finite
/// and invertible, else the qform when qform_code > 0 and valid, else pixdim scaling (nibabel's
/// base affine: x flipped, centred). Appends warnings: fallbacks, unknown left/right, qform and
/// sform that disagree (loudly when in handedness).
WorldTransform chooseWorldFromVoxel(const io::NiftiHeader& header, std::string_view fileName,
                                    Warnings& warnings);

/// nibabel's `get_base_affine`: pixdim scaling, x flipped, origin at the centre voxel.
Mat4 pixdimWorldFromVoxel(const io::NiftiHeader& header);

/// Orientation letters of the voxel axes, e.g. "LAS": the world direction each voxel axis
/// points towards (R/L, A/P, S/I), as nibabel's aff2axcodes reports for axis-aligned images.
std::string orientationLetters(const Mat4& worldFromVoxel);

/// The paper's alignment: a transform that stretches the voxel box `dims` onto the box of the
/// reference volume (`referenceDims`, `referenceWorldFromVoxel`), centre on centre, axis on axis.
Mat4 fitWorldFromVoxel(const std::array<std::int64_t, 3>& dims,
                       const std::array<std::int64_t, 3>& referenceDims,
                       const Mat4& referenceWorldFromVoxel);

}  // namespace boldray
