#pragma once
// Reading NIfTI files: `.nii`, `.nii.gz`, and `.hdr`/`.img` pairs (either name given), both
// byte orders, NIfTI-1 and NIfTI-2. The data come back as raw voxels in host byte order;
// `convertToFloat` applies the datatype and scl_slope/scl_inter.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "boldray/io/nifti_header.h"

namespace boldray::io {

/// Limits that protect the reader from hostile or mistaken files.
struct ReadOptions {
  /// Largest voxel data the reader will allocate, in bytes (default 8 GiB).
  std::int64_t maxDataBytes = std::int64_t{8} << 30;
};

/// A header with the file that holds its voxels.
struct NiftiFileInfo {
  std::string headerPath;  ///< the file the header was read from
  std::string dataPath;    ///< the same file, or the `.img` of a pair
  NiftiHeader header;
  Warnings warnings;
};

/// A whole image: header and raw voxels (host byte order, `header.dataBytes` bytes).
struct NiftiImage {
  NiftiFileInfo info;
  std::vector<std::uint8_t> data;

  const NiftiHeader& header() const { return info.header; }
  /// Raw bytes of 3D volume `t` (0-based).
  std::span<const std::uint8_t> volumeBytes(std::int64_t t) const;
};

/// Reads and validates the header only (cheap; used by `boldray info`).
NiftiFileInfo readNiftiInfo(const std::string& path);

/// Reads header and data. Throws an Error naming the file and field on any problem.
NiftiImage readNifti(const std::string& path, const ReadOptions& options = {});

/// Converts `count` raw voxels (host byte order) to float, applying the header's scaling.
void convertToFloat(const NiftiHeader& header, std::span<const std::uint8_t> raw, float* out);

/// One channel (0 = R, 1 = G, 2 = B) of RGB24/RGBA32 voxels as float 0–255.
void convertChannelToFloat(const NiftiHeader& header, std::span<const std::uint8_t> raw,
                           int channel, float* out);

}  // namespace boldray::io
