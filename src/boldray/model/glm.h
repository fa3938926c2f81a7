#pragma once
// The first-level GLM, fitted at every voxel of a mask from one pass over the run: each time
// point is read once, in order, and added to each voxel's sufficient statistics (XᵀY and the
// lagged sums the AR(1) model needs), so memory stays a few dozen numbers a voxel whatever the
// run's length. OLS, or AR(1) prewhitening as nipy and nilearn do it: each voxel's AR(1)
// coefficient from its OLS residuals, truncated to bins of 0.01, then the model refitted with
// the design and data whitened by it (the first row kept as it is). The residuals' lag-1
// correlation underestimates the noise's — the design (its drift above all) takes low
// frequencies out of them — so by default it is corrected for the design first, as fmristat
// does (Worsley et al. 2002, first order); without it, p values on null runs are too small.
// A voxel's estimate from one run is noisy too (±0.08 at 160 time points), and a ρ too small
// makes z too large as surely as a biased one: fmristat and FSL's FILM smooth the estimates
// over space before whitening, and so can the caller (ArEstimate::smooth).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "boldray/model/design.h"

namespace boldray::model {

enum class NoiseModel { Ols, Ar1 };
const std::vector<std::string>& noiseModelNames();  ///< "ols", "ar1"
NoiseModel noiseModelFromName(const std::string& name);

/// The model fitted at the voxels of a mask.
struct GlmFit {
  std::size_t regressors = 0;   ///< p, the design's columns
  std::int64_t timePoints = 0;  ///< n
  NoiseModel noise = NoiseModel::Ar1;
  std::vector<std::int64_t> voxels;  ///< the mask: indices into the run's grid, ascending
  std::vector<double> beta;          ///< p per voxel, voxel after voxel
  std::vector<double> sigma2;        ///< residual variance of the (whitened) model, per voxel
  std::vector<float> rho;            ///< the AR(1) coefficient used (binned; 0 for OLS)
  std::vector<float> mean;           ///< the voxel's mean signal
  /// (X̃ᵀX̃)⁻¹, p × p row-major, per AR bin (one for OLS), and each voxel's bin.
  std::vector<std::vector<double>> inverseGram;
  std::vector<std::uint16_t> bin;
  /// The residuals' smoothness, FWHM in voxels along each axis (0: none measured): from the
  /// OLS residuals' mean correlation ρ̄ between neighbours, FWHM = √(−2 ln 2 / ln ρ̄) (AFNI's
  /// classic estimate, exact for a Gaussian autocorrelation). Needs the grid's dims.
  std::array<double, 3> smoothnessFwhmVoxels{0, 0, 0};
  double degreesOfFreedom() const { return double(timePoints) - double(regressors); }
};

/// A contrast's maps at the fit's voxels. An F contrast (rows > 1) has f, z, p and, for the
/// picture's colour, the rows' root-mean-square effect and % signal change; no variance or t.
struct ContrastMaps {
  std::size_t rows = 1;
  std::vector<float> effect, variance, t, f, z, p, percentSignalChange;
};

/// How the AR(1) coefficients are estimated.
struct ArEstimate {
  int bins = 100;  ///< ρ rounded to the nearest 1/bins (nipy's and nilearn's bins: 100)
  /// Truncated toward zero instead, as nipy and nilearn do (which makes ρ 0.005 low on average).
  bool truncate = false;
  bool correctBias = true;  ///< for the design (false: the residuals' own, nipy's and nilearn's)
  /// The voxels' estimates (in the order of GlmFit::voxels) smoothed over space, in place, before
  /// they are binned; none: each voxel's own (nipy's and nilearn's).
  std::function<void(std::vector<double>& rho)> smooth;
  /// Each voxel's coefficient (in the order of GlmFit::voxels) from an earlier fit, used as it
  /// is instead of estimated (a live model between its refits); null: estimated.
  const std::vector<float>* given = nullptr;
};

/// Adds a run's time points, in order, to every voxel's sufficient statistics; then fits.
class GlmAccumulator {
 public:
  /// Throws an Error naming the collinear columns of a rank-deficient design, or when there
  /// are fewer time points than regressors.
  /// `dims`: the run's grid, for the residuals' smoothness (its neighbours' sums); {0, 0, 0}:
  /// not measured.
  GlmAccumulator(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                 std::array<std::int64_t, 3> dims = {0, 0, 0});
  /// A run that grows (a live run): the caller appends a row to `design` (which must outlive
  /// the accumulator) before each `add`, and fits the rows added so far with some of the
  /// columns (fitRows). Nothing is checked until a fit.
  static GlmAccumulator growing(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                                std::array<std::int64_t, 3> dims = {0, 0, 0});
  /// Time point `t` (the next one: 0, 1, …) of the run, as every voxel of its grid.
  void add(std::int64_t t, const float* volume);
  std::int64_t added() const { return next_; }
  const std::vector<std::int64_t>& voxels() const { return voxels_; }
  /// The fit at the voxels (all time points added).
  GlmFit fit(NoiseModel noise, const ArEstimate& ar = {}) const;
  /// The fit of the time points added so far with the design's `columns` (indices, ascending):
  /// the same as an accumulator over those rows and columns would give. Throws an Error as the
  /// constructor does for a rank-deficient or too short design.
  GlmFit fitRows(NoiseModel noise, const ArEstimate& ar,
                 const std::vector<std::size_t>& columns) const;

 private:
  GlmAccumulator(const DesignMatrix& design, std::vector<std::int64_t> voxels,
                 std::array<std::int64_t, 3> dims, bool growing);
  const DesignMatrix* design_;
  bool growing_ = false;
  std::size_t p_ = 0;
  std::int64_t n_ = 0, next_ = 0;
  std::vector<std::int64_t> voxels_;
  // Per voxel, the data less its first value (which leaves the fit but the constant's β as it
  // is, and keeps the sums small): S0 = Σ x_t y_t, S1 = Σ x_t y_{t−1}, S2 = Σ x_{t−1} y_t (p
  // each), Q0 = Σ y_t², Q1 = Σ y_t y_{t−1}, the previous value and the first.
  std::vector<double> s0_, s1_, s2_, q0_, q1_, previous_;
  std::vector<float> first_;
  // The smoothness: per voxel and axis the next voxel's place in voxels_ (−1: none) and
  // Σ y_t y'_t with it.
  std::vector<std::int64_t> neighbour_;
  std::vector<double> cross_;
  /// From the OLS fit: β (p per voxel), each voxel's residual sum of squares and XᵀX (p × p).
  /// The per-voxel sums of some columns: the members' own, or a copy of those columns'.
  struct Sums;
  Sums sumsOf(const std::vector<std::size_t>& columns) const;
  std::array<double, 3> smoothness(const Sums& sums, const std::vector<double>& olsBeta,
                                   const std::vector<double>& rss,
                                   const std::vector<double>& gram) const;
};

/// The contrast `weights` (one per design column) of the fit: effect cβ, its variance
/// σ² c(X̃ᵀX̃)⁻¹cᵀ, t, z from t with the fit's degrees of freedom (accurate far into the tail),
/// one-sided p, and percent signal change (100 · effect / the voxel's mean).
ContrastMaps contrastMaps(const GlmFit& fit, const std::vector<double>& weights);
/// An F contrast's maps: F = (Cβ)ᵀ (C (X̃ᵀX̃)⁻¹ Cᵀ)⁻¹ (Cβ) / (q σ²) over the q rows of C (each a
/// weight per regressor, linearly independent), its p from F(q, dof) and z with the same upper
/// tail (nipy's and nilearn's F contrast). Throws an Error for rows that are not.
ContrastMaps fContrastMaps(const GlmFit& fit, const std::vector<std::vector<double>>& rows);

/// z with the upper-tail probability of t on `dof` degrees of freedom.
double zFromT(double t, double dof);
/// The upper-tail probability of z under N(0, 1).
double pFromZ(double z);

}  // namespace boldray::model
