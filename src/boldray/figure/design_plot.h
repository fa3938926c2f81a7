#pragma once
// The design matrix as a picture, as SPM and nilearn show it: one column per regressor, time
// running down, each column scaled by its largest magnitude onto grey (black −1, white +1), the
// regressors' names above and the scans' numbers beside.

#include <string>

#include "boldray/model/design.h"

namespace boldray::figure {

/// Writes the design's picture to `path` as PNG, atomically.
void writeDesignPng(const std::string& path, const model::DesignMatrix& design);

}  // namespace boldray::figure
