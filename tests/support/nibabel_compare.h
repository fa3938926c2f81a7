#pragma once
// One comparison of boldray's reading of a file with nibabel's (tests/oracle/nibabel_oracle.py):
// dims, datatype, transform codes, orientation, the chosen affine, sform, qform (≤ 1e-4 mm),
// effective scaling and voxel values.

#include <nlohmann/json.hpp>
#include <string>

#include "boldray/io/nifti_reader.h"

namespace boldray::test {

void expectMatchesNibabel(const std::string& path, const io::NiftiImage& image,
                          const nlohmann::json& oracle);

}  // namespace boldray::test
