#pragma once
// The group level of a batch with a model (`batch --glm`): the subjects whose runs lie on one
// grid (a standard space such as MNI152's, or one acquisition's) combined by a one-sample t test
// over their first contrast's effect maps (each subject's runs averaged first; fixed effects
// within a subject, no mixed effects) — the summary-statistics approach of SPM's and FSL's
// second level.

#include <optional>
#include <string>
#include <vector>

#include "boldray/batch/run_job.h"

namespace boldray::batch {

struct GroupLevel {
  std::string contrast;  ///< the contrast's label
  int subjects = 0;
  std::string summary;            ///< one line for the report
  std::string picture;            ///< relative to the batch's folder
  std::vector<std::string> maps;  ///< the same
  std::string clustersJson;       ///< its clusters (boldray clusters --json), by z
};

/// The group level of the runs' records (run.json texts), written under outDir/group: effect
/// (the mean), t and z maps, and a picture of z over the first subject's anatomy drawn as
/// `look` draws a run. Empty when fewer than three subjects have a model on one grid.
std::optional<GroupLevel> groupLevel(const std::vector<std::string>& records, const BatchLook& look,
                                     const std::string& outDir);

}  // namespace boldray::batch
