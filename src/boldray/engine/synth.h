#pragma once
// Look-alikes of the paper's two datasets (docs/architecture.md, "Benchmark conditions"): a
// structural 256×256×128 int16 volume and a 4D int16 BOLD run with block-design activation, written
// as NIfTI with correct affines. Deterministic from the seed.

#include <cstdint>
#include <string>

#include "boldray/util/error.h"

namespace boldray::engine {

/// The shape of one of the paper's datasets.
struct DatasetShape {
  std::int64_t funcDims[3];
  double funcSpacingMm[3];
  std::int64_t timePoints;
  double trSeconds;
};

/// Dataset 1: 64×64×24 × 126, TR 3 s; dataset 2: 80×80×41 × 114, TR 2.5 s.
DatasetShape datasetShape(int dataset);

/// Where the real anatomy comes from when it is installed (Debian's mricron-data).
inline constexpr const char* kRealAnatomyPath = "/usr/share/mricron/templates/ch2bet.nii.gz";

/// Writes `outDir/anat.nii.gz` and `outDir/func.nii.gz`. Uses `anatomySource` (resampled) when
/// that file exists, else a phantom. Returns a one-line description of what was written.
std::string synthesizeDataset(int dataset, const std::string& outDir, std::uint64_t seed,
                              const std::string& anatomySource, Warnings& warnings);

}  // namespace boldray::engine
