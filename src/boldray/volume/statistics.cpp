#include "boldray/volume/statistics.h"

#include <algorithm>
#include <cmath>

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

std::vector<double> percentilesOfNonZero(std::span<const float> values,
                                         std::span<const double> fractions) {
  const std::size_t stride = std::max<std::size_t>(1, values.size() / 2'000'000);
  std::vector<double> kept;
  kept.reserve(values.size() / stride + 1);
  for (std::size_t i = 0; i < values.size(); i += stride)
    if (values[i] != 0.0f && std::isfinite(values[i])) kept.push_back(values[i]);
  return percentiles(std::move(kept), fractions);
}

}  // namespace boldray
