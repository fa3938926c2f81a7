#pragma once
// What a NIfTI file holds and where it sits in the world, as `boldray info --json` prints it and
// `boldray.info` (Python) returns it.

#include <string>

namespace boldray::engine {

/// One JSON object: dims, datatype, pixdim, TR, scaling, qform/sform, the chosen
/// `world_from_voxel` (row-major 4×4) and its source, orientation letters, warnings. Throws Error
/// naming the file and field for a bad header.
std::string describeFileJson(const std::string& path);

}  // namespace boldray::engine
