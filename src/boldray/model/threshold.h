#pragma once
// The height thresholds of a contrast's map that users trust, as nilearn's threshold_stats_img
// and FSL offer them: a z, an uncorrected p, a false discovery rate (Benjamini–Hochberg) or
// Bonferroni's family-wise rate. Each is one-sided, on the contrast's positive tail (a
// t contrast, as FSL and SPM test it: the negative tail is the contrast's negation).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace boldray::model {

enum class HeightControl { Z, P, Fdr, Bonferroni };

struct HeightThreshold {
  HeightControl control = HeightControl::Z;
  double value = 3.1;  ///< z; p; q; α
  bool operator==(const HeightThreshold&) const = default;
};

/// "z 3.1", "p < 0.001", "FDR q < 0.05", "Bonferroni p < 0.05": for legends and sidecars.
std::string heightThresholdText(const HeightThreshold& threshold);

/// Benjamini–Hochberg over the m values of `p`: the largest p_(k) with p_(k) ≤ k·q/m, so that
/// the voxels with p at or below it are the discoveries; −1 when there are none.
double fdrCutoff(std::span<const float> p, double q);

/// Which voxels pass: z ≥ the value for a z threshold, else p at or below the threshold's cutoff
/// over the m voxels (FDR's, α/m, or the p itself). 1 passes, 0 does not.
std::vector<std::uint8_t> passingVoxels(const HeightThreshold& threshold, std::span<const float> z,
                                        std::span<const float> p);

/// The smallest cluster extent k (voxels) whose family-wise p is at most `alpha` for clusters
/// formed at z ≥ `z` in a search volume of `voxels` with the smoothness `fwhmVoxels`, by Gaussian
/// random field theory as FSL's cluster and SPM use it (Friston et al. 1994): E[clusters] =
/// resels · EC density, E[size] = E[supra-threshold voxels] / E[clusters], P(size ≥ k) =
/// exp(−β k^(2/3)), P(largest ≥ k) = 1 − exp(−E[clusters] · P(size ≥ k)). The expected count of
/// supra-threshold voxels is voxels · Φc(z), or `observed` when more (conservative where the
/// null's tail is heavier than the normal's). 0 where the theory does not hold: a field rougher
/// than a FWHM of one voxel on an axis.
int clusterExtentForFwe(double z, double voxels, const std::array<double, 3>& fwhmVoxels,
                        double observed, double alpha = 0.05);

}  // namespace boldray::model
