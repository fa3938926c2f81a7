#pragma once
// A BIDS dataset as `boldray batch` reads it: every BOLD run, paired with its subject's (and
// session's) T1w, its events.tsv and its JSON sidecar. Raw datasets
// (`sub-*/[ses-*/]func/*_bold.nii[.gz]`) and derivatives in the same layout (fMRIPrep's
// `space-NAME_desc-preproc_bold` with its `desc-preproc_T1w`, chosen by `space`). Only names
// and sidecars are read here: a broken NIfTI file fails its run when that run is rendered.

#include <optional>
#include <string>
#include <vector>

namespace boldray::batch {

/// One BOLD run and what belongs with it. Paths are the dataset root joined with the file's
/// place in it.
struct BidsRun {
  std::string id;  ///< the BOLD file's name without `_bold.nii[.gz]`: unique in a dataset
  std::string subject, session, task, run;                  ///< entity labels; empty when absent
  std::string boldPath, anatPath, eventsPath, sidecarPath;  ///< empty when there is none
  std::optional<double> sidecarTrSeconds;                   ///< the sidecar's RepetitionTime
  std::vector<std::string> warnings;  ///< what the scan found odd (anatomy from elsewhere, ...)
  std::string error;                  ///< why this run cannot be rendered (no anatomy), or empty
};

/// Which runs a batch takes.
struct RunSelection {
  std::vector<std::string> subjects;  ///< labels, with or without "sub-"; empty: all
  std::string task;                   ///< empty: all
  std::string space;                  ///< derivatives: the `space-` label; empty: raw files
};

struct BidsDataset {
  std::string root;
  std::string name;           ///< dataset_description.json's Name, else the folder's name
  std::vector<BidsRun> runs;  ///< sorted by id
};

/// Scans `root`. Throws Error naming the folder when it is not a dataset (no sub-* folders) or
/// when the selection leaves no run (saying which subjects, tasks and spaces there are).
BidsDataset scanBidsDataset(const std::string& root, const RunSelection& selection);

/// A run as one line of JSON, and back (how MPI ranks hand runs to each other).
std::string runToJson(const BidsRun& run);
BidsRun runFromJson(const std::string& json);

}  // namespace boldray::batch
