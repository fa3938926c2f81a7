// `boldray glm`: a run's first-level model — its events or block design convolved with an HRF,
// drift, OLS or AR(1) — fitted over the run read once, and the contrasts' maps written as a BIDS
// derivative (effect, variance, t, z, p, percent signal change), with the design and the model.

#include <cstdio>

#include "boldray/engine/glm.h"
#include "boldray/figure/design_plot.h"
#include "boldray/frontend/command_line.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct GlmCommandOptions {
  engine::GlmOptions glm;
  std::string out;
};

void runGlm(const GlmCommandOptions& o) {
  engine::heightThreshold(o.glm.model);  // two thresholds fail before the fit
  const engine::GlmResult r = engine::fitGlm(o.glm);
  printWarnings(r.warnings);
  std::vector<std::string> written = engine::writeGlmOutputs(r, o.glm, o.out);
  const std::string png = engine::glmOutputPrefix(o.glm, o.out) + "_design.png";
  figure::writeDesignPng(png, r.design);
  written.push_back(png);
  std::printf("%s: %zu regressors, %zu brain voxels, %s, %.0f degrees of freedom\n",
              o.glm.funcPath.c_str(), r.design.columnCount(), r.fit.voxels.size(),
              engine::nameOf(engine::noiseModelChoiceNames(), o.glm.model.noise).c_str(),
              r.fit.degreesOfFreedom());
  for (const engine::GlmContrast& c : r.contrasts) {
    std::size_t above = 0;
    float peak = 0;
    for (float z : c.maps.z) {
      above += z > 3.1f;
      peak = std::max(peak, z);
    }
    std::printf("  contrast %s: %zu voxels at z > 3.1 (uncorrected), peak z %.2f\n",
                c.expression.c_str(), above, peak);
  }
  std::printf("wrote %zu files in %s\n", written.size(), o.out.c_str());
}

}  // namespace

void addGlmCommand(CLI::App& app) {
  auto o = std::make_shared<GlmCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "glm",
      "Fit a run's first-level GLM (events or blocks, HRF, drift, OLS or AR(1)) and write "
      "each contrast's effect, variance, t, z, p and % signal change maps");
  cmd->add_option("--func", o->glm.funcPath, "The run (4D NIfTI)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--events", o->glm.eventsPath,
                  "BIDS events.tsv: onset, duration, trial_type (a regressor each), modulation")
      ->check(CLI::ExistingFile);
  cmd->add_option("--blocks", o->glm.blocks, "A block design instead: REST,TASK[,OFFSET] seconds")
      ->delimiter(',')
      ->expected(2, 3);
  cmd->add_option("--tr", o->glm.repetitionTimeSeconds,
                  "Seconds between volumes (default: the header's pixdim[4])");
  frontend::addModelOptions(*cmd, o->glm.model);
  cmd->add_option("--cluster-size", o->glm.clusters.minVoxels,
                  "The thresholded z map: drop clusters smaller than K voxels (default: random "
                  "field theory's at the data's smoothness, at least 4)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--cluster-connectivity", o->glm.clusters.connectivity,
                  "Neighbours of a cluster voxel: 6, 18 or 26 (default)")
      ->check(CLI::IsMember({6, 18, 26}));
  cmd->add_option("--out", o->out, "Folder for the maps, design.tsv and model.json")->required();
  cmd->callback([o] { runGlm(*o); });
}

}  // namespace boldray::cli
