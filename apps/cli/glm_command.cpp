// `boldray glm`: a run's first-level model — its events or block design convolved with an HRF,
// drift, OLS or AR(1) — fitted over the run read once, and the contrasts' maps written as a BIDS
// derivative (effect, variance, t, z, p, percent signal change), with the design and the model.

#include <cstdio>

#include "boldray/engine/glm.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct GlmCommandOptions {
  engine::GlmOptions glm;
  std::string hrf = "spm", drift = "cosine", noise = "ar1";
  std::optional<double> tr;
  std::string out;
};

void runGlm(GlmCommandOptions o) {
  o.glm.design.hrf = model::hrfFromName(o.hrf);
  o.glm.design.drift = model::driftFromName(o.drift);
  o.glm.noise = model::noiseModelFromName(o.noise);
  o.glm.repetitionTimeSeconds = o.tr;
  const engine::GlmResult r = engine::fitGlm(o.glm);
  printWarnings(r.warnings);
  const std::vector<std::string> written = engine::writeGlmOutputs(r, o.glm, o.out);
  std::printf("%s: %zu regressors, %zu brain voxels, %s, %.0f degrees of freedom\n",
              o.glm.funcPath.c_str(), r.design.columnCount(), r.fit.voxels.size(), o.noise.c_str(),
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
  cmd->add_option("--tr", o->tr, "Seconds between volumes (default: the header's pixdim[4])");
  cmd->add_option("--confounds", o->glm.confoundsPath,
                  "A confounds TSV (fMRIPrep's desc-confounds_timeseries.tsv); n/a cells take "
                  "the column's mean")
      ->check(CLI::ExistingFile);
  cmd->add_option("--confound-columns", o->glm.confoundColumns,
                  "Its columns: names, or the presets motion6 (default) and motion24")
      ->delimiter(',');
  cmd->add_option("--hrf", o->hrf,
                  "spm (default), spm+derivative, spm+derivative+dispersion, glover, "
                  "glover+derivative")
      ->check(CLI::IsMember(model::hrfNames()));
  cmd->add_option("--drift", o->drift, "cosine (default: up to --high-pass), polynomial, none")
      ->check(CLI::IsMember(model::driftNames()));
  cmd->add_option("--high-pass", o->glm.design.highPassHz,
                  "Cosine drift's cutoff in Hz (default 1/128, as SPM)");
  cmd->add_option("--drift-order", o->glm.design.driftOrder, "Polynomial drift's order")
      ->check(CLI::Range(0, 10));
  cmd->add_option("--slice-time-ref", o->glm.design.sliceTimeRef,
                  "Where in the TR the volume was taken, 0-1 (default 0, as nilearn)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--oversampling", o->glm.design.oversampling,
                  "Convolution grid steps per TR (default 50, as nilearn)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--noise-model", o->noise, "ar1 (default, as nilearn) or ols")
      ->check(CLI::IsMember(model::noiseModelNames()));
  cmd->add_option("--contrast", o->glm.contrasts,
                  "Over the regressors' names: task, faces-houses, 0.5*a+0.5*b (repeatable; "
                  "default: the first trial type)");
  cmd->add_option("--out", o->out, "Folder for the maps, design.tsv and model.json")->required();
  cmd->callback([o] { runGlm(*o); });
}

}  // namespace boldray::cli
