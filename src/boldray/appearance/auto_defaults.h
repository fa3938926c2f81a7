#pragma once
// Defaults that work on real data without flags: an anatomy window from the header or from
// robust percentiles, an activation threshold from the noise of the activity itself.

#include "boldray/appearance/transfer_function.h"
#include "boldray/volume/activity.h"
#include "boldray/volume/functional_series.h"

namespace boldray {

/// Fractions of the non-zero voxels that bound the default window when the header has none.
inline constexpr double kWindowLowFraction = 0.02;
inline constexpr double kWindowHighFraction = 0.998;

/// The header's cal_min/cal_max when they form a range, else the robust percentiles above.
Window defaultWindow(const Volume& volume, double calMin, double calMax);

/// Scale of the activity (value(t) − baseline) of a run.
struct ActivityScale {
  double noiseSigma = 0;    ///< robust σ (1.4826·MAD) of the activity inside the brain
  double threshold = 0;     ///< |activity| below this shows nothing: `kThresholdSigmas`·σ
  double maxMagnitude = 1;  ///< |activity| mapped to full colour and opacity
};
inline constexpr double kThresholdSigmas = 3.5;

/// Estimates the activity scale from up to 16 evenly spread time points, inside the mask where
/// the baseline exceeds 20% of its 98th percentile.
ActivityScale estimateActivityScale(FunctionalSeries& series, const Volume& baseline);
/// The same for activity made a time point at a time (only the sampled time points are made).
ActivityScale estimateActivityScale(const ActivitySource& source, const Volume& baseline);
/// The same from precomputed activity volumes (any measure), masked by `baseline`.
ActivityScale estimateActivityScale(const std::vector<Volume>& activity, const Volume& baseline);

/// A z or t map's default threshold: 3.1 (one-sided p < 0.001 for z, FSL's cluster default).
inline constexpr double kStatisticThreshold = 3.1;
/// Scale of a statistical map: the threshold above, full colour at the 99.95th percentile of
/// |value| (at least 1.5 × the threshold).
ActivityScale statisticalMapScale(const Volume& map);

}  // namespace boldray
