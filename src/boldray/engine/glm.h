#pragma once
// A run's first-level model from its files — the events (or a block design), the design, the
// fit over the run read once in order, the contrasts — and its maps written as a BIDS
// derivative (`boldray glm`).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boldray/engine/model_options.h"
#include "boldray/engine/options.h"
#include "boldray/model/confounds.h"
#include "boldray/model/contrast.h"
#include "boldray/model/glm.h"
#include "boldray/volume/activity.h"
#include "boldray/volume/functional_series.h"
#include "boldray/volume/macrocell_grid.h"
#include "boldray/volume/spatial_smoothing.h"
#include "boldray/volume/volume.h"

namespace boldray::engine {

struct GlmOptions {
  std::string funcPath;
  std::string eventsPath;                       ///< a BIDS events.tsv, or
  std::vector<double> blocks;                   ///< REST,TASK[,OFFSET] seconds
  std::optional<double> repetitionTimeSeconds;  ///< replaces the header's
  ModelOptions model;
  ClusterSpec clusters;  ///< the thresholded maps' extent (minVoxels 0: the default)
  bool operator==(const GlmOptions&) const = default;
};

struct GlmContrast {
  std::string expression, label;
  std::vector<std::vector<double>> rows;  ///< the weights: one row (t), or several (F)
  model::ContrastMaps maps;               ///< at the fit's voxels
};
/// `expression`'s contrast of a fit of `design`: its rows and maps (a t contrast's, or an F
/// contrast's for rows joined by `;`). Throws an Error naming an unknown regressor.
GlmContrast makeContrast(const std::string& expression, const model::DesignMatrix& design,
                         const model::GlmFit& fit);

struct GlmResult {
  Grid grid;  ///< the run's voxel grid
  double repetitionTimeSeconds = 0;
  model::DesignMatrix design;
  std::vector<model::Event> events;  ///< the design's (the file's, or the block design's)
  model::GlmFit fit;                 ///< at the brain mask's voxels
  std::vector<GlmContrast> contrasts;
  Warnings warnings;
  /// A map of the grid: `values` at the fit's voxels, 0 elsewhere.
  Volume volumeOf(const std::vector<float>& values) const;
};

/// The model a study's load options ask for: their run's name, events or blocks, TR, model and
/// cluster extent (one rule for the study, batch and Python).
GlmOptions glmOptionsOf(const LoadOptions& load);

/// The events of the options: the file's (warned of when past `runSeconds`), or the block
/// design's up to `runSeconds`. Throws an Error naming the file, or for neither.
std::vector<model::Event> modelEvents(const GlmOptions& options, double runSeconds,
                                      Warnings& warnings);
/// Voxel indices (among `among`, when given) whose value is at least `fraction` of the 98th
/// percentile of the non-zero ones: the model's automatic mask.
std::vector<std::int64_t> voxelsAbove(const std::vector<float>& values, double fraction,
                                      const std::vector<std::int64_t>* among = nullptr);
/// The non-zero voxels of the mask at `path`, which must lie on the run's grid (else an Error
/// naming the file and what differs).
std::vector<std::int64_t> voxelsOfMask(const std::string& path, const Grid& run);

/// Smoothing of values at `voxels` of `grid` by a Gaussian of `fwhmMm`, normalized by the
/// smoothed mask so that the mask's edge is not pulled toward the zeros beyond it (as fmristat
/// smooths its AR coefficients); none for 0. Keeps a reference to `voxels`.
std::function<void(std::vector<double>&)> maskedSmoothing(double fwhmMm, const Grid& grid,
                                                          const std::vector<std::int64_t>& voxels);

/// Fits the model to `run` (its TR already set; `options.funcPath` names it in messages). The
/// brain mask: voxels whose mean over the run is at least a fifth of the
/// 98th percentile of the means (the rule the activity measures use), among those the first
/// volume shows above a tenth of its own (so the sums are kept for the brain only). Throws an
/// Error naming the file and the field on bad input.
GlmResult fitGlm(const FunctionalSeries& run, const GlmOptions& options);
/// The same for the run `options.funcPath` names, read on demand.
GlmResult fitGlm(const GlmOptions& options);

/// A fitted model as a study draws it: the voxels of its first contrast that pass the height
/// threshold and the cluster extent, that contrast's effect there in % signal change (the map),
/// its z everywhere in the mask (the opacity), and the run cleaned of the model's nuisance —
/// drift, confounds, the constant — as % signal change, a time point at a time.
struct ModelPicture {
  std::shared_ptr<const GlmResult> result;  ///< the fit, shared by the pictures drawn from it
  GlmContrast shownContrast;                ///< the contrast shown (one of the fit's, or another)
  model::HeightThreshold height;
  int extent = 1;                     ///< k: smaller clusters are dropped
  double zCutoff = 0;                 ///< the smallest z shown (infinity: none passes)
  std::vector<std::int64_t> shown;    ///< indices into result.fit.voxels, ascending
  Volume map;                         ///< % signal change of the effect at `shown`, 0 elsewhere
  Volume z;                           ///< z at the fit's voxels, 0 elsewhere
  MacrocellGrid mapCells;             ///< the map's value ranges
  std::vector<std::size_t> nuisance;  ///< the design columns the cleaned run leaves out
  GaussianKernel smoothing;           ///< the fit's, applied to the run before cleaning

  const GlmContrast& contrast() const { return shownContrast; }
  /// One line for a user: the contrast, the threshold and extent, what shows (voxels, peak z,
  /// median % signal change).
  std::string summary() const;
  /// Time point `t` of the run, cleaned: 100 · (y − X_nuisance β_nuisance) / mean at the shown
  /// voxels, 0 elsewhere. `out` holds the run's time point `t` on entry.
  void cleanInPlace(std::int64_t t, Volume& out) const;
  /// Run voxel `index`'s course cleaned as above, and the model's fit of it (the task columns'
  /// part) on the same scale; both empty outside the fit's mask.
  std::pair<std::vector<float>, std::vector<float>> course(std::int64_t index,
                                                           const FunctionalSeries& run) const;
};

/// What of a fitted model a picture shows — its contrast, height threshold and cluster extent —
/// as against what is fitted: a study changes it without fitting again (Study::showModel).
struct ModelShown {
  std::string contrast;  ///< an expression over the regressors; "": the load's first
  model::HeightThreshold height;
  int extent = 0;  ///< k voxels; 0: the default (random field theory's, at least 4)
  bool operator==(const ModelShown&) const = default;
};
/// What `load` shows of its model.
ModelShown modelShownOf(const LoadOptions& load);
/// `load` showing `shown`: its first contrast, height threshold and cluster extent replaced (so
/// that its words are the picture's).
LoadOptions withModelShown(LoadOptions load, const ModelShown& shown);
/// `picture`'s fit drawn as `options` shows it (their first contrast: one of the fit's, or a new
/// expression over its regressors), without fitting again. Throws an Error for a contrast
/// naming an unknown regressor.
ModelPicture redrawModel(const ModelPicture& picture, const LoadOptions& options);

/// Thresholds `contrast` of `result`'s fit (a cluster extent of `clusters.minVoxels`, 0: the
/// default) and makes its volumes.
ModelPicture drawModel(std::shared_ptr<const GlmResult> result, GlmContrast contrast,
                       const ModelOptions& options, const ClusterSpec& clusters);

/// The voxels of `contrast` that pass `height` in clusters of at least an extent on the run's
/// grid: `clusters.minVoxels`, or when 0 the larger of kDefaultModelExtent and the extent random
/// field theory gives a family-wise p of 0.05 at the residuals' smoothness (as FSL's cluster).
struct ShownVoxels {
  std::vector<std::int64_t> voxels;  ///< indices into result.fit.voxels, ascending
  int extent = 1;                    ///< the extent used
};
ShownVoxels shownVoxels(const GlmResult& result, const GlmContrast& contrast,
                        const model::HeightThreshold& height, const ClusterSpec& clusters);

/// Writes, atomically, into `dir`: PREFIX_contrast-LABEL_stat-{effect,variance,t,z,p,psc}_
/// statmap.nii.gz per contrast, its z at the voxels shownVoxels keeps as
/// PREFIX_contrast-LABEL_stat-z_desc-thresholded_statmap.nii.gz (FSL's thresh_zstat),
/// PREFIX_design.tsv and PREFIX_model.json (the model, the mask's
/// size, the degrees of freedom). PREFIX: the run's name less `_bold` and its extension. Returns
/// the paths.
/// A contrast's maps by the names of their files' `stat-` entity: effect, variance, t, z, p, psc
/// (an F contrast: F, z, p).
std::vector<std::pair<std::string, const std::vector<float>*>> statMaps(
    const model::ContrastMaps& maps);
/// `contrast`'s z at the voxels shownVoxels keeps, 0 elsewhere (FSL's thresh_zstat).
std::vector<float> thresholdedZ(const GlmResult& result, const GlmContrast& contrast,
                                const model::HeightThreshold& height, const ClusterSpec& clusters);

/// DIR/PREFIX, the start of every output's path.
std::string glmOutputPrefix(const GlmOptions& options, const std::string& dir);
std::vector<std::string> writeGlmOutputs(const GlmResult& result, const GlmOptions& options,
                                         const std::string& dir);

}  // namespace boldray::engine
