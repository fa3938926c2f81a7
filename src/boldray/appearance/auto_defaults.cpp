#include "boldray/appearance/auto_defaults.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <cmath>

#include "boldray/volume/statistics.h"

namespace boldray {

Window defaultWindow(const Volume& volume, double calMin, double calMax) {
  if (std::isfinite(calMin) && std::isfinite(calMax) && calMax > calMin) return {calMin, calMax};
  const double fractions[2] = {kWindowLowFraction, kWindowHighFraction};
  const auto p = percentilesOfNonZero(volume, fractions);
  if (!(p[1] > p[0])) return {p[0] - 0.5, p[0] + 0.5};  // a constant image still shows
  return {p[0], p[1]};
}

namespace {

/// The scale from |activity| at up to 16 of `n` time points inside the mask of `baseline`.
/// `valuesAt(t, indices, out)` writes the activity of time point `t` at voxels `indices`; the
/// time points are read in parallel (on demand, each is inflated from the file).
template <class ValuesAt>
ActivityScale scaleOf(std::int64_t n, const Volume& baseline, ValuesAt&& valuesAt) {
  const double top[1] = {0.98};
  const double maskLevel = 0.2 * percentilesOfNonZero(baseline.voxels, top)[0];
  std::vector<std::size_t> mask;
  for (std::size_t i = 0; i < baseline.voxels.size(); ++i)
    if (baseline.voxels[i] > maskLevel) mask.push_back(i);
  // Time point 0 is often the baseline itself (zero activity): sample from 1 on when possible.
  const std::int64_t first = n > 1 ? 1 : 0;
  const std::int64_t picks = std::min<std::int64_t>(16, n - first);
  const std::size_t stride = std::max<std::size_t>(1, mask.size() * picks / 2'000'000);
  std::vector<std::size_t> indices;
  for (std::size_t m = 0; m < mask.size(); m += stride) indices.push_back(mask[m]);
  std::vector<double> magnitudes(indices.size() * static_cast<std::size_t>(picks));
  parallel::forEach(std::int64_t{0}, picks, [&](std::int64_t k) {
    const std::int64_t t = first + (picks > 1 ? k * (n - 1 - first) / (picks - 1) : 0);
    double* out = magnitudes.data() + static_cast<std::size_t>(k) * indices.size();
    valuesAt(t, indices, out);
    for (std::size_t j = 0; j < indices.size(); ++j) out[j] = std::abs(out[j]);
  });
  ActivityScale s;
  if (magnitudes.empty()) return s;
  // Most voxels are inactive at most times: the median |activity| is noise. For a
  // zero-mean normal, median |x| = 0.6745 σ.
  const double fractions[2] = {0.5, 0.9995};
  const auto p = percentiles(std::move(magnitudes), fractions);
  s.noiseSigma = p[0] / 0.6745;
  s.threshold = kThresholdSigmas * s.noiseSigma;
  s.maxMagnitude = std::max(p[1], 2.0 * s.threshold);
  if (!(s.maxMagnitude > 0)) s.maxMagnitude = 1;
  return s;
}

/// scaleOf over time points made whole by `make(t, volume)` (into a scratch volume per thread,
/// not a series' cache); `valueOf(volume, i)` the activity.
template <class Make, class ValueOf>
ActivityScale scaleOfMade(std::int64_t n, const Volume& baseline, Make&& make, ValueOf&& valueOf) {
  parallel::PerThread<Volume> made;
  return scaleOf(n, baseline,
                 [&](std::int64_t t, const std::vector<std::size_t>& indices, double* out) {
                   Volume& v = made.local();
                   make(t, v);
                   for (std::size_t j = 0; j < indices.size(); ++j) out[j] = valueOf(v, indices[j]);
                 });
}

}  // namespace

ActivityScale estimateActivityScale(FunctionalSeries& series, const Volume& baseline) {
  return scaleOfMade(
      series.timePoints(), baseline,
      [&](std::int64_t t, Volume& out) { series.convertInto(t, out); },
      [&](const Volume& v, std::size_t i) { return double(v.voxels[i]) - baseline.voxels[i]; });
}

ActivityScale estimateActivityScale(const std::vector<Volume>& activity, const Volume& baseline) {
  return scaleOf(static_cast<std::int64_t>(activity.size()), baseline,
                 [&](std::int64_t t, const std::vector<std::size_t>& indices, double* out) {
                   const Volume& a = activity[static_cast<std::size_t>(t)];
                   for (std::size_t j = 0; j < indices.size(); ++j) out[j] = a.voxels[indices[j]];
                 });
}

ActivityScale estimateActivityScale(const ActivitySource& source, const Volume& baseline) {
  return scaleOfMade(
      source.timePoints(), baseline, [&](std::int64_t t, Volume& out) { source.compute(t, out); },
      [](const Volume& v, std::size_t i) { return double(v.voxels[i]); });
}

ActivityScale statisticalMapScale(const Volume& map) {
  ActivityScale s;
  s.threshold = kStatisticThreshold;
  std::vector<float> magnitudes;
  for (float v : map.voxels)
    if (std::isfinite(v) && v != 0) magnitudes.push_back(std::abs(v));
  const double top[1] = {0.9995};
  const double high = magnitudes.empty() ? 0 : percentilesOfNonZero(magnitudes, top)[0];
  s.maxMagnitude = std::max(high, 1.5 * s.threshold);
  return s;
}

}  // namespace boldray
