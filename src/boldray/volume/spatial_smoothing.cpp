#include "boldray/volume/spatial_smoothing.h"

#include <cmath>

#include "boldray/util/error.h"
#include "boldray/util/parallel.h"

namespace boldray {
namespace {

/// scipy's "reflect" boundary: (d c b a | a b c d | d c b a), for any offset.
std::int64_t reflect(std::int64_t i, std::int64_t n) {
  if (n == 1) return 0;
  const std::int64_t period = 2 * n;
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - 1 - i;
}

/// One axis's pass over the volume: each line along `axis` convolved with `w`. A line is copied
/// once with its mirrored ends, so the taps read without a boundary test; lines are independent,
/// so they are shared out over the cores.
void smoothAxis(std::vector<float>& voxels, const std::array<std::int64_t, 3>& dims, int axis,
                const std::vector<double>& w) {
  const auto r = std::int64_t(w.size() / 2);
  const std::int64_t n = dims[std::size_t(axis)];
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? dims[0] : dims[0] * dims[1];
  const std::int64_t lines = dims[0] * dims[1] * dims[2] / n;
  parallel::forRanges(
      std::int64_t{0}, lines, std::int64_t{64}, [&](std::int64_t first, std::int64_t last) {
        std::vector<double> padded(static_cast<std::size_t>(n + 2 * r));
        for (std::int64_t l = first; l < last; ++l) {
          // The line's first voxel: l over the two other axes, in x-fastest order.
          const std::int64_t start = axis == 0   ? l * dims[0]
                                     : axis == 1 ? (l / dims[0]) * dims[0] * dims[1] + l % dims[0]
                                                 : l;
          for (std::int64_t i = -r; i < n + r; ++i)
            padded[std::size_t(i + r)] = voxels[std::size_t(start + reflect(i, n) * stride)];
          for (std::int64_t i = 0; i < n; ++i) {
            double sum = 0;
            const double* at = &padded[std::size_t(i)];
            for (std::size_t k = 0; k < w.size(); ++k) sum += w[k] * at[k];
            voxels[std::size_t(start + i * stride)] = float(sum);
          }
        }
      });
}

}  // namespace

GaussianKernel gaussianKernel(double fwhmMm, const Grid& grid) {
  if (!(fwhmMm >= 0)) throw Error("--smooth-fwhm: " + std::to_string(fwhmMm) + " mm is negative");
  GaussianKernel k;
  if (fwhmMm == 0) return k;
  const Vec3 spacing = grid.spacingMm();
  for (int a = 0; a < 3; ++a) {
    const double sigma = fwhmMm / std::sqrt(8 * std::log(2.0)) / spacing[a];
    const auto radius = std::int64_t(4.0 * sigma + 0.5);  // scipy's truncate = 4
    std::vector<double>& w = k.weights[std::size_t(a)];
    double sum = 0;
    for (std::int64_t i = -radius; i <= radius; ++i) {
      w.push_back(std::exp(-0.5 * double(i * i) / (sigma * sigma)));
      sum += w.back();
    }
    for (double& v : w) v /= sum;
  }
  return k;
}

void smoothVolume(Volume& volume, const GaussianKernel& kernel) {
  if (kernel.empty()) return;
  for (int a = 0; a < 3; ++a)
    if (kernel.weights[std::size_t(a)].size() > 1)
      smoothAxis(volume.voxels, volume.grid.dims, a, kernel.weights[std::size_t(a)]);
}

double smoothedAt(const GaussianKernel& kernel, const std::array<std::int64_t, 3>& dims,
                  std::int64_t index, const std::function<double(std::int64_t)>& value) {
  if (kernel.empty()) return value(index);
  const std::int64_t x = index % dims[0], y = index / dims[0] % dims[1],
                     z = index / (dims[0] * dims[1]);
  const auto& wx = kernel.weights[0];
  const auto& wy = kernel.weights[1];
  const auto& wz = kernel.weights[2];
  const auto rx = std::int64_t(wx.size() / 2), ry = std::int64_t(wy.size() / 2),
             rz = std::int64_t(wz.size() / 2);
  double sum = 0;
  for (std::int64_t k = -rz; k <= rz; ++k)
    for (std::int64_t j = -ry; j <= ry; ++j) {
      const double wjk = wz[std::size_t(k + rz)] * wy[std::size_t(j + ry)];
      const std::int64_t row =
          (reflect(z + k, dims[2]) * dims[1] + reflect(y + j, dims[1])) * dims[0];
      for (std::int64_t i = -rx; i <= rx; ++i)
        sum += wjk * wx[std::size_t(i + rx)] * value(row + reflect(x + i, dims[0]));
    }
  return sum;
}

}  // namespace boldray
