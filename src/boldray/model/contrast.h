#pragma once
// Contrasts over a design's columns, written as users write them: `task`, `faces-houses`,
// `0.5*faces+0.5*houses`, `2*a - b`.

#include <string>
#include <vector>

#include "boldray/model/design.h"

namespace boldray::model {

/// The weights (one per design column) of `expression`: terms `[NUMBER*]NAME` joined by + and −.
/// Throws an Error naming an unknown column (and listing the known ones) or a malformed term.
std::vector<double> contrastWeights(const std::string& expression, const DesignMatrix& design);

/// A name for file names: the expression with its operators spelled out (`faces-houses` →
/// `facesMinusHouses`), as BIDS entity values allow letters and digits only.
std::string contrastLabel(const std::string& expression);

}  // namespace boldray::model
