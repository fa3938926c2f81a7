#include "boldray/volume/world_transform.h"

#include <cmath>
#include <cstdio>

#include "boldray/io/nifti_transform.h"

namespace boldray {
namespace {

Mat4 toMillimetres(Mat4 m, double mmPerUnit) {
  if (mmPerUnit == 1.0) return m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m.m[r][c] *= mmPerUnit;
  return m;
}

std::string codeName(int code) {
  switch (code) {
    case 1:
      return "scanner";
    case 2:
      return "aligned";
    case 3:
      return "Talairach";
    case 4:
      return "MNI";
    case 5:
      return "template";
    default:
      return "unknown";
  }
}

}  // namespace

std::string_view transformSourceName(TransformSource source) {
  switch (source) {
    case TransformSource::Sform:
      return "sform";
    case TransformSource::Qform:
      return "qform";
    case TransformSource::Pixdim:
      return "pixdim";
    case TransformSource::Fit:
      return "fit";
  }
  return "?";
}

Mat4 pixdimWorldFromVoxel(const io::NiftiHeader& h) {
  Mat4 m = Mat4::identity();
  const double zoom[3] = {h.pixdim[1], h.pixdim[2], h.pixdim[3]};
  m.m[0][0] = -zoom[0];
  m.m[1][1] = zoom[1];
  m.m[2][2] = zoom[2];
  m.m[0][3] = static_cast<double>(h.dim[1] - 1) / 2.0 * zoom[0];
  m.m[1][3] = -static_cast<double>(h.dim[2] - 1) / 2.0 * zoom[1];
  m.m[2][3] = -static_cast<double>(h.dim[3] - 1) / 2.0 * zoom[2];
  return m;
}

WorldTransform chooseWorldFromVoxel(const io::NiftiHeader& h, std::string_view fileName,
                                    Warnings& warnings) {
  const std::string file(fileName);
  const double mm = h.mmPerSpatialUnit();
  std::optional<Mat4> sform;
  if (h.sformCode > 0) {
    const Mat4 m = io::sformWorldFromVoxel(h);
    if (inverseAffine(m))
      sform = toMillimetres(m, mm);
    else
      warnings.push_back(file + ": sform: matrix is singular or not finite; ignoring it");
  }
  std::optional<Mat4> qform;
  if (h.qformCode > 0) {
    if (auto m = io::qformWorldFromVoxel(h); m && inverseAffine(*m))
      qform = toMillimetres(*m, mm);
    else
      warnings.push_back(file + ": qform: quaternion is invalid (b²+c²+d² > 1); ignoring it");
  }

  if (sform && qform) {
    const double diff = maxAbsDifference(*sform, *qform);
    if ((sform->det3() < 0) != (qform->det3() < 0)) {
      warnings.push_back(file +
                         ": WARNING: qform and sform disagree in handedness (a left-right "
                         "flip); using the sform (" +
                         codeName(h.sformCode) + ")");
    } else if (diff > 1e-3) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g", diff);
      warnings.push_back(file + ": qform and sform differ by up to " + buf +
                         " mm; using the sform (" + codeName(h.sformCode) + ")");
    }
  }
  if (sform) return {*sform, TransformSource::Sform, h.sformCode};
  if (qform) return {*qform, TransformSource::Qform, h.qformCode};
  warnings.push_back(file +
                     ": no usable sform or qform: placing voxels by pixdim only; "
                     "left and right are unknown (shown as radiological LAS, as FSL does)");
  return {toMillimetres(pixdimWorldFromVoxel(h), mm), TransformSource::Pixdim, 0};
}

std::string orientationLetters(const Mat4& worldFromVoxel) {
  static constexpr char kPositive[3] = {'R', 'A', 'S'};
  static constexpr char kNegative[3] = {'L', 'P', 'I'};
  std::string letters;
  bool used[3] = {false, false, false};
  for (int c = 0; c < 3; ++c) {
    const Vec3 axis = worldFromVoxel.column(c);
    int best = -1;
    for (int w = 0; w < 3; ++w)
      if (!used[w] && (best < 0 || std::abs(axis[w]) > std::abs(axis[best]))) best = w;
    used[best] = true;
    letters += axis[best] >= 0 ? kPositive[best] : kNegative[best];
  }
  return letters;
}

Mat4 fitWorldFromVoxel(const std::array<std::int64_t, 3>& dims,
                       const std::array<std::int64_t, 3>& referenceDims,
                       const Mat4& referenceWorldFromVoxel) {
  // Voxel box [-0.5, n-0.5] of one volume onto the same box of the reference, per axis.
  Mat4 referenceVoxelFromVoxel = Mat4::identity();
  for (int a = 0; a < 3; ++a) {
    const double s = static_cast<double>(referenceDims[a]) / static_cast<double>(dims[a]);
    referenceVoxelFromVoxel.m[a][a] = s;
    referenceVoxelFromVoxel.m[a][3] = 0.5 * s - 0.5;
  }
  return referenceWorldFromVoxel * referenceVoxelFromVoxel;
}

}  // namespace boldray
