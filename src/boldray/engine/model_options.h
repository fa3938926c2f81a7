#pragma once
// What a front end asks of a run's model (`boldray glm`, and `--glm` in every front end): the
// design beyond the events, the noise model, the contrasts and the height threshold. The
// events, the block design, the TR and the cluster extent are the load options' own.

#include <optional>
#include <string>
#include <vector>

#include "boldray/model/design.h"
#include "boldray/model/glm.h"
#include "boldray/model/threshold.h"

namespace boldray::engine {

/// fmristat's default (fmrilm's fwhm_rho): on null runs of `synth --realistic` each voxel's own
/// estimate lets 0.19 % of the voxels pass z 3.1, where 0.097 % is nominal.
inline constexpr double kDefaultArSmoothFwhmMm = 15;

struct ModelOptions {
  std::string confoundsPath;                               ///< a confounds TSV, or none
  std::vector<std::string> confoundColumns = {"motion6"};  ///< names and presets
  model::DesignSpec design;
  model::NoiseModel noise = model::NoiseModel::Ar1;
  std::vector<std::string> contrasts;  ///< empty: the first trial type; the first is drawn
  std::string maskPath;     ///< the voxels to fit (non-zero), on the run's grid; "": automatic
  double smoothFwhmMm = 0;  ///< Gaussian smoothing of each volume before the fit (0: none)
  /// The AR(1) coefficients smoothed over the mask, FWHM in mm, before whitening (fmristat's
  /// 15 mm; 0: each voxel's own, as nilearn).
  double arSmoothFwhmMm = kDefaultArSmoothFwhmMm;
  /// The height threshold: at most one of these (none: z 3.1).
  std::optional<double> zThreshold, pThreshold, fdrQ, bonferroniAlpha;
  bool operator==(const ModelOptions&) const = default;
};

/// The height threshold the options name; throws an Error when more than one is given.
model::HeightThreshold heightThreshold(const ModelOptions& options);

/// The smallest cluster extent a drawn model uses when `--cluster-size` is not given (k voxels
/// at 26-connectivity; random field theory's, at the data's smoothness, when larger): with z 3.1
/// on an unsmoothed run (too rough for the theory), a null run's picture is empty in at least
/// 95 % of seeds (tests/cli/glm_test.py measures it).
inline constexpr int kDefaultModelExtent = 4;

}  // namespace boldray::engine
