#pragma once
// Spatial Gaussian smoothing of a volume as fMRI tools do it before a fit (`--smooth-fwhm`): a
// FWHM in mm made a σ per voxel axis from the grid's spacing, applied axis by axis exactly as
// scipy.ndimage.gaussian_filter does (kernel radius ⌊4σ + ½⌋, weights normalized to sum 1, the
// edge mirrored with the edge voxel repeated: "reflect"), so that scipy is its oracle. Hand-
// written: Debian's libraries offer no separable filter on our Volume without a copy into their
// own image type (ITK, VTK) and back, which costs more than the filter.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "boldray/volume/volume.h"

namespace boldray {

struct GaussianKernel {
  std::array<std::vector<double>, 3> weights;  ///< per axis, 2r + 1 taps (empty: no smoothing)
  bool empty() const { return weights[0].empty(); }
};

/// The kernel of `fwhmMm` on `grid`'s spacing; empty for 0. Throws for a negative FWHM.
GaussianKernel gaussianKernel(double fwhmMm, const Grid& grid);
/// As scipy's gaussian_filter with the kernel's σ per axis (in place).
void smoothVolume(Volume& volume, const GaussianKernel& kernel);
/// The smoothed value at voxel `index` of a grid of `dims` whose voxels `value` reads — the same
/// sum as smoothVolume's at that voxel, for one voxel's time course without a whole volume.
double smoothedAt(const GaussianKernel& kernel, const std::array<std::int64_t, 3>& dims,
                  std::int64_t index, const std::function<double(std::int64_t)>& value);

}  // namespace boldray
