#pragma once
// Robust statistics over voxel values, for defaults that work without flags.

#include <span>
#include <vector>

namespace boldray {

/// Percentiles (fractions in [0,1]) of the finite, non-zero values. Uses at most ~2M evenly
/// strided values, so it costs the same on any volume size. Empty input gives zeros.
std::vector<double> percentilesOfNonZero(std::span<const float> values,
                                         std::span<const double> fractions);

/// Percentiles of arbitrary values (all kept, finite only), sorting a copy.
std::vector<double> percentiles(std::vector<double> values, std::span<const double> fractions);

}  // namespace boldray
