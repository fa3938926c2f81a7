#include "boldray/io/nifti_transform.h"

#include <cmath>
#include <limits>

namespace boldray::io {

std::optional<Mat4> qformWorldFromVoxel(const NiftiHeader& h) {
  const double b = h.quatern[0], c = h.quatern[1], d = h.quatern[2];
  if (!std::isfinite(b) || !std::isfinite(c) || !std::isfinite(d)) return std::nullopt;
  double w2 = 1.0 - (b * b + c * c + d * d);
  // nibabel's tolerance for float32 rounding of a unit quaternion; beyond it the qform is invalid.
  const double threshold = -3.0 * std::numeric_limits<float>::epsilon();
  if (w2 < threshold) return std::nullopt;
  const double a = w2 < 0 ? 0.0 : std::sqrt(w2);
  const double qfac = h.pixdim[0] < 0 ? -1.0 : 1.0;
  const double dx = h.pixdim[1], dy = h.pixdim[2], dz = h.pixdim[3] * qfac;
  Mat4 m = Mat4::identity();
  m.m[0][0] = (a * a + b * b - c * c - d * d) * dx;
  m.m[0][1] = 2 * (b * c - a * d) * dy;
  m.m[0][2] = 2 * (b * d + a * c) * dz;
  m.m[1][0] = 2 * (b * c + a * d) * dx;
  m.m[1][1] = (a * a + c * c - b * b - d * d) * dy;
  m.m[1][2] = 2 * (c * d - a * b) * dz;
  m.m[2][0] = 2 * (b * d - a * c) * dx;
  m.m[2][1] = 2 * (c * d + a * b) * dy;
  m.m[2][2] = (a * a + d * d - c * c - b * b) * dz;
  for (int i = 0; i < 3; ++i) m.m[i][3] = h.qoffset[i];
  if (!m.isFinite()) return std::nullopt;
  return m;
}

Mat4 sformWorldFromVoxel(const NiftiHeader& h) {
  Mat4 m = Mat4::identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m.m[r][c] = h.srow[r][c];
  return m;
}

QformParams qformFromWorldFromVoxel(const Mat4& worldFromVoxel) {
  QformParams q;
  Vec3 col[3];
  for (int c = 0; c < 3; ++c) {
    col[c] = worldFromVoxel.column(c);
    q.spacing[c] = length(col[c]);
    col[c] = q.spacing[c] > 0 ? col[c] * (1.0 / q.spacing[c]) : Vec3{};
  }
  for (int i = 0; i < 3; ++i) q.qoffset[i] = worldFromVoxel.m[i][3];
  const double det = dot(col[0], cross(col[1], col[2]));
  q.qfac = det < 0 ? -1.0 : 1.0;
  if (det < 0) col[2] = col[2] * -1.0;
  const double r11 = col[0].x, r12 = col[1].x, r13 = col[2].x;
  const double r21 = col[0].y, r22 = col[1].y, r23 = col[2].y;
  const double r31 = col[0].z, r32 = col[1].z, r33 = col[2].z;
  double a = r11 + r22 + r33 + 1.0, b, c, d;
  if (a > 0.5) {
    a = 0.5 * std::sqrt(a);
    b = 0.25 * (r32 - r23) / a;
    c = 0.25 * (r13 - r31) / a;
    d = 0.25 * (r21 - r12) / a;
  } else {
    const double xd = 1.0 + r11 - (r22 + r33);
    const double yd = 1.0 + r22 - (r11 + r33);
    const double zd = 1.0 + r33 - (r11 + r22);
    if (xd > 1.0) {
      b = 0.5 * std::sqrt(xd);
      c = 0.25 * (r12 + r21) / b;
      d = 0.25 * (r13 + r31) / b;
      a = 0.25 * (r32 - r23) / b;
    } else if (yd > 1.0) {
      c = 0.5 * std::sqrt(yd);
      b = 0.25 * (r12 + r21) / c;
      d = 0.25 * (r23 + r32) / c;
      a = 0.25 * (r13 - r31) / c;
    } else {
      d = 0.5 * std::sqrt(zd);
      b = 0.25 * (r13 + r31) / d;
      c = 0.25 * (r23 + r32) / d;
      a = 0.25 * (r21 - r12) / d;
    }
    if (a < 0) b = -b, c = -c, d = -d;
  }
  q.quatern = {b, c, d};
  return q;
}

}  // namespace boldray::io
