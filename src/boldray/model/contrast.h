#pragma once
// Contrasts over a design's columns, written as users write them: `task`, `faces-houses`,
// `0.5*faces+0.5*houses`, `2*a - b`; an F contrast as its rows joined by `;` (`faces;houses`:
// any effect of either, as FSL's F-tests and nilearn's contrast matrices ask).

#include <string>
#include <vector>

#include "boldray/model/design.h"

namespace boldray::model {

/// The weights (one per design column) of `expression`: terms `[NUMBER*]NAME` joined by + and −.
/// Throws an Error naming an unknown column (and listing the known ones) or a malformed term.
std::vector<double> contrastWeights(const std::string& expression, const DesignMatrix& design);

/// The rows of `expression`: one weight vector per `;`-separated part (one row: a t contrast).
/// Throws as contrastWeights does, or for an empty row.
std::vector<std::vector<double>> contrastRows(const std::string& expression,
                                              const DesignMatrix& design);

/// A name for file names: the expression with its operators spelled out (`faces-houses` →
/// `facesMinusHouses`, `faces;houses` → `facesAndHouses`), as BIDS entity values allow letters and
/// digits only.
std::string contrastLabel(const std::string& expression);

}  // namespace boldray::model
