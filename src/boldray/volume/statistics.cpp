#include "boldray/volume/statistics.h"

#include <algorithm>
#include <cmath>

#include "boldray/volume/bricked_volume.h"

namespace boldray {

std::vector<double> percentiles(std::vector<double> values, std::span<const double> fractions) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  std::vector<double> out(fractions.size(), 0.0);
  if (values.empty()) return out;
  // Two order statistics per fraction by selection (linear time), not a full sort: the same
  // values, several times faster on the millions of voxels a default window looks at.
  for (std::size_t i = 0; i < fractions.size(); ++i) {
    const double pos = std::clamp(fractions[i], 0.0, 1.0) * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double f = pos - static_cast<double>(lo);
    const auto loAt = values.begin() + static_cast<std::ptrdiff_t>(lo);
    std::nth_element(values.begin(), loAt, values.end());
    const double low = *loAt;
    const double high = hi == lo ? low : *std::min_element(loAt + 1, values.end());
    out[i] = low * (1 - f) + high * f;
  }
  return out;
}

namespace {

/// At most ~2M evenly strided values are looked at, whatever the volume's size.
std::size_t strideFor(std::size_t count) {
  return std::max<std::size_t>(1, count / 2'000'000);
}

/// Calls f(value) for voxels 0, stride, 2·stride, … (x fastest) of a bricked volume.
template <typename F>
void forEachStridedValue(const Volume& volume, std::size_t stride, F&& f) {
  const auto& d = volume.grid.dims;
  std::int64_t x = 0, y = 0, z = 0;
  const auto step = static_cast<std::int64_t>(stride);
  while (z < d[2]) {
    f(volume.at(x, y, z));
    for (x += step; x >= d[0] && z < d[2];) {
      x -= d[0];
      if (++y == d[1]) y = 0, ++z;
    }
  }
}

}  // namespace

std::vector<double> percentilesOfNonZero(const Volume& volume, std::span<const double> fractions) {
  if (!volume.isBricked()) return percentilesOfNonZero(volume.voxels, fractions);
  const BrickedVolume& b = *volume.bricked;
  const std::size_t stride = strideFor(static_cast<std::size_t>(volume.grid.voxelCount()));
  if (!b.isCompact()) {
    std::vector<double> kept;
    forEachStridedValue(volume, stride, [&](float v) {
      if (v != 0.0f && std::isfinite(v)) kept.push_back(v);
    });
    return percentiles(std::move(kept), fractions);
  }
  // Counts of each int16 value: the order statistics of the same values as above.
  std::vector<std::int64_t> counts(65536, 0);
  std::int64_t n = 0;
  forEachStridedValue(volume, stride, [&](float v) {
    if (v == 0.0f) return;
    ++counts[static_cast<std::size_t>(std::lround(v - b.compactOffset) + 32768)];
    ++n;
  });
  std::vector<double> out(fractions.size(), 0.0);
  if (n == 0) return out;
  const auto orderStatistic = [&](std::int64_t rank) {  // the rank-th smallest, from 0
    std::int64_t below = 0;
    for (std::size_t bin = 0; bin < counts.size(); ++bin) {
      below += counts[bin];
      if (below > rank) return double(bin) - 32768.0 + double(b.compactOffset);
    }
    return 0.0;
  };
  for (std::size_t i = 0; i < fractions.size(); ++i) {
    const double pos = std::clamp(fractions[i], 0.0, 1.0) * static_cast<double>(n - 1);
    const auto lo = static_cast<std::int64_t>(std::floor(pos));
    const double f = pos - static_cast<double>(lo);
    const double low = orderStatistic(lo);
    const double high = lo + 1 < n ? orderStatistic(lo + 1) : low;
    out[i] = low * (1 - f) + high * f;
  }
  return out;
}

std::vector<double> percentilesOfNonZero(std::span<const float> values,
                                         std::span<const double> fractions) {
  const std::size_t stride = strideFor(values.size());
  std::vector<double> kept;
  kept.reserve(values.size() / stride + 1);
  for (std::size_t i = 0; i < values.size(); i += stride)
    if (values[i] != 0.0f && std::isfinite(values[i])) kept.push_back(values[i]);
  return percentiles(std::move(kept), fractions);
}

}  // namespace boldray
