#pragma once
// Confounds from a TSV by column name, as fMRIPrep writes them
// (`*_desc-confounds_timeseries.tsv`): the columns the model adds to its design.

#include <cstdint>
#include <string>
#include <vector>

#include "boldray/model/design.h"

namespace boldray::model {

/// The column names `requested` stands for: each name as it is, and the presets `motion6`
/// (trans_x, trans_y, trans_z, rot_x, rot_y, rot_z) and `motion24` (those, their
/// `_derivative1`, `_power2` and `_derivative1_power2`).
std::vector<std::string> confoundColumnNames(const std::vector<std::string>& requested);

/// The `columns` of the TSV at `path` (presets expanded), one row per time point. `n/a` — the
/// first row of fMRIPrep's derivative columns — becomes the column's mean over its other rows,
/// so it adds nothing to the fit there. Throws an Error naming the file: missing columns (all of
/// them), rows other than `timePoints`, a cell that is not a number (with its line).
Confounds readConfounds(const std::string& path, const std::vector<std::string>& columns,
                        std::int64_t timePoints);

}  // namespace boldray::model
