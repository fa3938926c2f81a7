#pragma once
// A run's first-level model from its files — the events (or a block design), the design, the
// fit over the run read once in order, the contrasts — and its maps written as a BIDS
// derivative (`boldray glm`).

#include <optional>
#include <string>
#include <vector>

#include "boldray/model/confounds.h"
#include "boldray/model/contrast.h"
#include "boldray/model/glm.h"
#include "boldray/volume/volume.h"

namespace boldray::engine {

struct GlmOptions {
  std::string funcPath;
  std::string eventsPath;                       ///< a BIDS events.tsv, or
  std::vector<double> blocks;                   ///< REST,TASK[,OFFSET] seconds
  std::optional<double> repetitionTimeSeconds;  ///< replaces the header's
  std::string confoundsPath;                    ///< a confounds TSV (fMRIPrep's), or none
  std::vector<std::string> confoundColumns = {"motion6"};  ///< names and presets
  model::DesignSpec design;
  model::NoiseModel noise = model::NoiseModel::Ar1;
  std::vector<std::string> contrasts;  ///< empty: the first trial type
  bool operator==(const GlmOptions&) const = default;
};

struct GlmContrast {
  std::string expression, label;
  std::vector<double> weights;
  model::ContrastMaps maps;  ///< at the fit's voxels
};

struct GlmResult {
  Grid grid;  ///< the run's voxel grid
  double repetitionTimeSeconds = 0;
  model::DesignMatrix design;
  model::GlmFit fit;  ///< at the brain mask's voxels
  std::vector<GlmContrast> contrasts;
  Warnings warnings;
  /// A map of the grid: `values` at the fit's voxels, 0 elsewhere.
  Volume volumeOf(const std::vector<float>& values) const;
};

/// Fits the model. The brain mask: voxels whose mean over the run is at least a fifth of the
/// 98th percentile of the means (the rule the activity measures use), among those the first
/// volume shows above a tenth of its own (so the sums are kept for the brain only). Throws an
/// Error naming the file and the field on bad input.
GlmResult fitGlm(const GlmOptions& options);

/// Writes, atomically, into `dir`: PREFIX_contrast-LABEL_stat-{effect,variance,t,z,p,psc}_
/// statmap.nii.gz per contrast, PREFIX_design.tsv and PREFIX_model.json (the model, the mask's
/// size, the degrees of freedom). PREFIX: the run's name less `_bold` and its extension. Returns
/// the paths.
std::vector<std::string> writeGlmOutputs(const GlmResult& result, const GlmOptions& options,
                                         const std::string& dir);

}  // namespace boldray::engine
