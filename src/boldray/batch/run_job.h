#pragma once
// One run of a batch: the three modes' pictures, a turntable and the time-series movie, and a
// record of what was made (`run.json`: header summaries, warnings, the failure if any). A run's
// outputs are its own folder, `OUT/runs/ID/`; each file is written under a temporary name and
// renamed, and the record last, so a run without a complete record is made again.

#include <functional>
#include <optional>
#include <string>

#include "boldray/batch/bids_dataset.h"
#include "boldray/engine/options.h"
#include "boldray/volume/label_atlas.h"

namespace boldray::batch {

/// How every run of a batch is drawn: the options of `boldray render`, and the movies'.
struct BatchLook {
  engine::LoadOptions load;  ///< all but the files, the events and the TR, which come per run
  engine::AppearanceOptions appearance;
  engine::ViewOptions view;
  std::optional<double> time;  ///< the pictures' time point; default: the most active
  int turntableFrames = 72;
  int framesPerVolume = 1;
  std::optional<double> fps;  ///< both movies; default 24 (turntable) and 10 (time)
  /// The options as words: a run made with other options is made again.
  std::string fingerprint;
  /// When set (`--interactive`): the run's exported page (`boldray export`), from its files and
  /// the load options it was drawn with; written as `view.html`.
  std::function<std::string(const BidsRun&, const engine::LoadOptions&)> interactivePage;
};

/// The atlas the report labels clusters with: AAL, where mricron-data installed it.
std::optional<LabelAtlas> reportAtlas();

/// What became of a run.
struct RunOutcome {
  std::string record;  ///< run.json's text
  bool failed = false;
  bool skipped = false;  ///< its complete, up-to-date outputs were kept
};

/// The folder of a run's outputs, relative to the batch's output folder.
std::string runFolder(const BidsRun& run);

/// Makes `run`'s outputs under `outDir` (or keeps them: complete, newer than every input and
/// made with the same options; a failure is kept the same way unless `retryFailed`). A broken
/// or missing file fails the run, not the batch: the record says why. Throws only when the
/// batch must stop: interrupted (engine::Interrupted) or the output folder cannot be written.
RunOutcome processRun(const BidsRun& run, const BatchLook& look, const std::string& outDir,
                      bool retryFailed);

}  // namespace boldray::batch
