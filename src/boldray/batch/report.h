#pragma once
// The batch's report: `OUT/index.html`, one row per run with its pictures, movies, header
// summary, warnings and failure, and `OUT/report.json`, the runs' records in one file. Made only
// from the records, so a report is the same bytes whoever rendered the runs.

#include <optional>
#include <string>
#include <vector>

#include "boldray/batch/group.h"

namespace boldray::batch {

struct ReportInput {
  std::string datasetName;
  std::string datasetPath;
  std::string options;               ///< the look's options as words
  std::vector<std::string> records;  ///< run.json texts, in the dataset's run order
  int imageWidth = 512, imageHeight = 512;
  std::optional<GroupLevel> group;  ///< drawn at the top
};

/// Writes index.html and report.json under `outDir` (each to a temporary name, then renamed).
void writeReport(const std::string& outDir, const ReportInput& input);

}  // namespace boldray::batch
