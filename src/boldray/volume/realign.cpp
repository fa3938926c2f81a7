#include "boldray/volume/realign.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <mutex>

#include "boldray/util/error.h"
#include "boldray/util/parallel.h"
#include "boldray/volume/spatial_smoothing.h"

namespace boldray {
namespace {

/// Trilinear interpolation of `v` at `posVoxel`; false outside the voxel centres' box shrunk by
/// `margin` voxels (where a moved volume has no data, or data its smoothing has mirrored in).
bool sampleInside(const Volume& v, Vec3 posVoxel, double& out, double margin = 0) {
  const auto& d = v.grid.dims;
  if (!(posVoxel.x >= margin && posVoxel.y >= margin && posVoxel.z >= margin &&
        posVoxel.x <= double(d[0] - 1) - margin && posVoxel.y <= double(d[1] - 1) - margin &&
        posVoxel.z <= double(d[2] - 1) - margin))
    return false;
  const auto i = std::min<std::int64_t>(std::int64_t(posVoxel.x), d[0] - 2),
             j = std::min<std::int64_t>(std::int64_t(posVoxel.y), d[1] - 2),
             k = std::min<std::int64_t>(std::int64_t(posVoxel.z), d[2] - 2);
  const double fx = posVoxel.x - double(i), fy = posVoxel.y - double(j),
               fz = posVoxel.z - double(k);
  const std::int64_t sy = d[0], sz = d[0] * d[1];
  const float* p = &v.voxels[std::size_t(i + sy * j + sz * k)];
  const auto lerp = [](double a, double b, double f) { return a + f * (b - a); };
  const double c00 = lerp(p[0], p[1], fx), c10 = lerp(p[sy], p[sy + 1], fx),
               c01 = lerp(p[sz], p[sz + 1], fx), c11 = lerp(p[sz + sy], p[sz + sy + 1], fx);
  out = lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  return true;
}

/// Keys' cubic convolution weights (a = −1/2) of the four taps around a point `f` past the
/// second: exact at the voxels, third-order accurate between.
std::array<double, 4> cubicWeights(double f) {
  const double f2 = f * f, f3 = f2 * f;
  return {-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1, -1.5 * f3 + 2 * f2 + 0.5 * f,
          0.5 * f3 - 0.5 * f2};
}

/// Cubic interpolation of `v` at `posVoxel`, inside the box shrunk by `margin` (at least 1) only.
/// The estimate samples the moved volume so: trilinear interpolation blurs it by an amount that
/// changes with the sub-voxel position, and the blur's residual, projected on the reference's
/// gradients, biased the motion by 0.1 mm on realistic runs (cubic: under 0.01).
bool sampleCubic(const Volume& v, Vec3 posVoxel, double& out, double margin) {
  const auto& d = v.grid.dims;
  if (!(posVoxel.x >= margin && posVoxel.y >= margin && posVoxel.z >= margin &&
        posVoxel.x <= double(d[0] - 1) - margin && posVoxel.y <= double(d[1] - 1) - margin &&
        posVoxel.z <= double(d[2] - 1) - margin))
    return false;
  const std::int64_t i = std::int64_t(posVoxel.x), j = std::int64_t(posVoxel.y),
                     k = std::int64_t(posVoxel.z);
  const std::array<double, 4> wx = cubicWeights(posVoxel.x - double(i)),
                              wy = cubicWeights(posVoxel.y - double(j)),
                              wz = cubicWeights(posVoxel.z - double(k));
  const std::int64_t sy = d[0], sz = d[0] * d[1];
  const float* base = &v.voxels[std::size_t((i - 1) + sy * (j - 1) + sz * (k - 1))];
  double sum = 0;
  for (int c = 0; c < 4; ++c) {
    double plane = 0;
    for (int b = 0; b < 4; ++b) {
      const float* row = base + c * sz + b * sy;
      plane +=
          wy[std::size_t(b)] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
    sum += wz[std::size_t(c)] * plane;
  }
  out = sum;
  return true;
}

Volume smoothed(const Volume& volume, double fwhmMm) {
  Volume copy{volume.grid, volume.voxels, nullptr};
  smoothVolume(copy, gaussianKernel(fwhmMm, copy.grid));
  return copy;
}

/// The head: voxels above 15 % of the 98th percentile of the positive values.
double headThreshold(const std::vector<float>& voxels) {
  std::vector<float> positive;
  for (float v : voxels)
    if (v > 0) positive.push_back(v);
  if (positive.empty()) return 0;
  const auto at = positive.begin() + std::ptrdiff_t(0.98 * double(positive.size() - 1));
  std::nth_element(positive.begin(), at, positive.end());
  return 0.15 * double(*at);
}

}  // namespace

Mat4 RigidMotion::movedFromReference(Vec3 c) const {
  const auto rotation = [](int axis, double angle) {
    Mat4 r = Mat4::identity();
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    r.m[a][a] = std::cos(angle);
    r.m[a][b] = -std::sin(angle);
    r.m[b][a] = std::sin(angle);
    r.m[b][b] = std::cos(angle);
    return r;
  };
  const Mat4 r =
      rotation(2, rotationRad.z) * rotation(1, rotationRad.y) * rotation(0, rotationRad.x);
  return Mat4::translation(c + translationMm) * r * Mat4::translation(Vec3{} - c);
}

double framewiseDisplacementMm(const RigidMotion& before, const RigidMotion& after) {
  const Vec3 dt = after.translationMm - before.translationMm,
             dr = after.rotationRad - before.rotationRad;
  return std::abs(dt.x) + std::abs(dt.y) + std::abs(dt.z) +
         50 * (std::abs(dr.x) + std::abs(dr.y) + std::abs(dr.z));
}

Realigner::Realigner(const Volume& reference) : grid_(reference.grid) {
  const auto& d = grid_.dims;
  if (d[0] < 8 || d[1] < 8 || d[2] < 8)
    throw Error("realignment needs volumes of 8 voxels or more along each axis, not " +
                std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]));
  centreWorld_ = grid_.centreWorld();
  const double threshold = headThreshold(reference.voxels);
  if (!(threshold > 0)) throw Error("realignment: the reference volume has no signal");
  const Vec3 spacing = grid_.spacingMm();
  const double voxelMm = std::max({spacing.x, spacing.y, spacing.z});
  // Coarse: smoothed over 3 voxels, every second point of the fine level's; fine: over 2 voxels,
  // a point every 3 mm or so (SPM samples every 4 mm; small voxels need not all be summed).
  const int fine = std::max(1, int(std::floor(3.0 / voxelMm + 0.5)));
  for (const auto [fwhmVoxels, stride] : {std::pair{3.0, 2 * fine}, std::pair{2.0, fine}}) {
    Level& level = levels_.emplace_back();
    level.smoothFwhmMm = fwhmVoxels * voxelMm;
    const Volume f = smoothed(reference, level.smoothFwhmMm);
    const std::int64_t sy = d[0], sz = d[0] * d[1];
    // Near the grid's faces the smoothing mirrors what lies inside, and what lies outside moves
    // in: those voxels would pull the fit toward no motion.
    level.marginVoxels =
        std::ceil(4 * fwhmVoxels / 2.3548) + 1;  // the kernel's reach (4 σ), and one
    const auto m = std::int64_t(level.marginVoxels);
    for (std::int64_t k = m; k + m < d[2]; k += stride)
      for (std::int64_t j = m; j + m < d[1]; j += stride)
        for (std::int64_t i = m; i + m < d[0]; i += stride) {
          const std::int64_t at = i + sy * j + sz * k;
          if (!(reference.voxels[std::size_t(at)] > threshold)) continue;
          const float* v = &f.voxels[std::size_t(at)];
          const Vec3 gradientVoxel{0.5 * (v[1] - v[-1]), 0.5 * (v[sy] - v[-sy]),
                                   0.5 * (v[sz] - v[-sz])};
          // ∂F/∂world_c = Σ_a ∂F/∂voxel_a · ∂voxel_a/∂world_c.
          Vec3 g;
          for (int c = 0; c < 3; ++c)
            for (int a = 0; a < 3; ++a) g[c] += gradientVoxel[a] * grid_.voxelFromWorld.m[a][c];
          const Vec3 posWorld =
              grid_.worldFromVoxel.transformPoint({double(i), double(j), double(k)});
          // F(p + t + ω × (p − c)) changes by g·t + ω·((p − c) × g).
          const Vec3 arm = cross(posWorld - centreWorld_, g);
          level.points.push_back({posWorld, double(*v), {g.x, g.y, g.z, arm.x, arm.y, arm.z}});
        }
  }
  if (levels_.back().points.size() < 64)
    throw Error("realignment: the reference volume shows too little of the head");
}

Realigner::Estimate Realigner::estimate(const Volume& moving, const RigidMotion& start) const {
  if (moving.grid.dims != grid_.dims)
    throw Error("realignment: the volume's grid is not the reference's");
  Estimate result;
  result.motion = start;
  // A run's global intensity drifts (scanner heating: a few percent), and where the slab cuts
  // the head, a change of intensity looks like a move along z to least squares on intensities:
  // a seventh parameter scales the moved volume.
  using Vector7 = Eigen::Matrix<double, 7, 1>;
  using Matrix7 = Eigen::Matrix<double, 7, 7>;
  double gain = 1;
  for (const Level& level : levels_) {
    const Volume m = smoothed(moving, level.smoothFwhmMm);
    for (int iteration = 0; iteration < 40; ++iteration) {
      ++result.iterations;
      const Mat4 voxelFromReference =
          grid_.voxelFromWorld * result.motion.movedFromReference(centreWorld_);
      Matrix7 normal = Matrix7::Zero();
      Vector7 gradient = Vector7::Zero();
      double squares = 0, counted = 0;
      std::mutex sums;
      parallel::forRanges(std::size_t{0}, level.points.size(), std::size_t{8192},
                          [&](std::size_t b, std::size_t e) {
                            Matrix7 a = Matrix7::Zero();
                            Vector7 g = Vector7::Zero();
                            double s = 0, n = 0;
                            for (std::size_t p = b; p < e; ++p) {
                              const Point& point = level.points[p];
                              double value;
                              if (!sampleCubic(m, voxelFromReference.transformPoint(point.posWorld),
                                               value, level.marginVoxels))
                                continue;
                              const auto& d = point.jacobian;
                              const Vector7 j{d[0], d[1], d[2], d[3], d[4], d[5], point.value};
                              const double r = gain * value - point.value;
                              a.selfadjointView<Eigen::Lower>().rankUpdate(j);
                              g += r * j;
                              s += r * r;
                              n += 1;
                            }
                            std::lock_guard lock(sums);
                            normal += a;
                            gradient += g;
                            squares += s;
                            counted += n;
                          });
      if (counted < 64) throw Error("realignment: the volume has moved out of the grid");
      const Vector7 step = normal.selfadjointView<Eigen::Lower>().ldlt().solve(gradient);
      gain -= step[6];
      result.motion.translationMm = result.motion.translationMm - Vec3{step[0], step[1], step[2]};
      result.motion.rotationRad = result.motion.rotationRad - Vec3{step[3], step[4], step[5]};
      result.rmsResidual = std::sqrt(squares / counted);
      result.intensityScale = gain;
      // Converged when no point moves by more than a thousandth of a millimetre (rotations as
      // arcs at 100 mm).
      const double moved = std::abs(step[0]) + std::abs(step[1]) + std::abs(step[2]) +
                           100 * (std::abs(step[3]) + std::abs(step[4]) + std::abs(step[5]));
      if (moved < 1e-3) break;
    }
  }
  return result;
}

Volume Realigner::resample(const Volume& moving, const RigidMotion& motion) const {
  Volume out{grid_, std::vector<float>(std::size_t(grid_.voxelCount()), 0.0f), nullptr};
  const Mat4 voxelFromVoxel =
      grid_.voxelFromWorld * motion.movedFromReference(centreWorld_) * grid_.worldFromVoxel;
  const auto& d = grid_.dims;
  parallel::forRanges(
      std::int64_t{0}, d[2], std::int64_t{1}, [&](std::int64_t kb, std::int64_t ke) {
        for (std::int64_t k = kb; k < ke; ++k)
          for (std::int64_t j = 0; j < d[1]; ++j)
            for (std::int64_t i = 0; i < d[0]; ++i) {
              double value;
              if (sampleInside(moving,
                               voxelFromVoxel.transformPoint({double(i), double(j), double(k)}),
                               value))
                out.voxels[std::size_t(i + d[0] * (j + d[1] * k))] = float(value);
            }
      });
  return out;
}

}  // namespace boldray
