#include "boldray/util/math.h"

#include <algorithm>

namespace boldray {

std::optional<Mat4> inverseAffine(const Mat4& a) {
  if (!a.isFinite()) return std::nullopt;
  const double det = a.det3();
  // Every entry of the linear part: a file stored with its axes permuted has them anywhere
  // (voxel axes y, z, x: entries (0,2), (1,0), (2,1) only).
  double scale = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) scale += std::abs(a.m[r][c]);
  // Relative test: a 0.001 mm voxel is legitimate, a rank-deficient matrix is not.
  if (!(std::abs(det) > 1e-12 * scale * scale * scale) || scale == 0) return std::nullopt;
  const auto& m = a.m;
  Mat4 r = Mat4::identity();
  const double inv = 1.0 / det;
  r.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
  r.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
  r.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
  const Vec3 t{m[0][3], m[1][3], m[2][3]};
  for (int i = 0; i < 3; ++i) r.m[i][3] = -(r.m[i][0] * t.x + r.m[i][1] * t.y + r.m[i][2] * t.z);
  return r;
}

double maxAbsDifference(const Mat4& a, const Mat4& b) {
  double d = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) d = std::max(d, std::abs(a.m[i][j] - b.m[i][j]));
  return d;
}

}  // namespace boldray
