#pragma once
// Robust statistics over voxel values, for defaults that work without flags.

#include <span>
#include <vector>

#include "boldray/volume/volume.h"

namespace boldray {

/// Percentiles (fractions in [0,1]) of the finite, non-zero values. Uses at most ~2M evenly
/// strided values, so it costs the same on any volume size. Empty input gives zeros.
std::vector<double> percentilesOfNonZero(std::span<const float> values,
                                         std::span<const double> fractions);

/// The same over a volume's voxels (x fastest), held either way. For int16 bricks it counts
/// values instead of copying them: the same percentiles without a copy of the voxels.
std::vector<double> percentilesOfNonZero(const Volume& volume, std::span<const double> fractions);

/// Percentiles of arbitrary values (all kept, finite only), sorting a copy.
std::vector<double> percentiles(std::vector<double> values, std::span<const double> fractions);

}  // namespace boldray
