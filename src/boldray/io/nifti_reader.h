#pragma once
// Reading NIfTI files: `.nii`, `.nii.gz`, and `.hdr`/`.img` pairs (either name given), both
// byte orders, NIfTI-1 and NIfTI-2. The data come back as raw voxels in host byte order;
// `convertToFloat` applies the datatype and scl_slope/scl_inter.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "boldray/io/gzip_index.h"
#include "boldray/io/nifti_header.h"

namespace boldray::io {

/// Limits that protect the reader from hostile or mistaken files.
struct ReadOptions {
  /// Largest voxel data the reader will allocate, in bytes (default 8 GiB).
  std::int64_t maxDataBytes = std::int64_t{8} << 30;
  /// Uncompressed files in this machine's byte order are mapped (mmap), not read: nothing is
  /// copied, and only the pages in use stay in memory.
  bool mapUncompressed = true;
  /// A gzip file is indexed (GzipIndex), not inflated into memory: its volumes are read one at
  /// a time (on demand). Nothing the size of the data is allocated, so `maxDataBytes` does not
  /// apply.
  bool indexGzip = false;
};

/// A header with the file that holds its voxels.
struct NiftiFileInfo {
  std::string headerPath;  ///< the file the header was read from
  std::string dataPath;    ///< the same file, or the `.img` of a pair
  NiftiHeader header;
  Warnings warnings;
};

/// An image already in memory (a nibabel image or a numpy array from Python): the header as a
/// file's first bytes and the voxels, borrowed — kept alive by `owner` and never copied unless
/// they must be byte-swapped. Validated exactly as a file's header is.
struct NiftiMemoryImage {
  std::string name;                      ///< stands for the path in messages
  std::vector<std::uint8_t> header;      ///< 348 (NIfTI-1) or 540 (NIfTI-2) bytes
  std::span<const std::uint8_t> voxels;  ///< x fastest, in the header's byte order
  std::shared_ptr<const void> owner;     ///< holds `voxels` alive
};

/// Where an image comes from: a file (any path a user gives) or memory.
struct NiftiSource {
  NiftiSource(std::string filePath) : path(std::move(filePath)) {}
  NiftiSource(const char* filePath) : path(filePath) {}
  explicit NiftiSource(std::shared_ptr<const NiftiMemoryImage> image)
      : path(image->name), memory(std::move(image)) {}
  std::string path;  ///< the file, or the memory image's name
  std::shared_ptr<const NiftiMemoryImage> memory;
};

/// A whole image: header and raw voxels (host byte order, `header.dataBytes` bytes), read into
/// `data` or borrowed from memory.
struct NiftiImage {
  NiftiFileInfo info;
  /// The voxels, host byte order: in a buffer read (or byte-swapped) into, in a memory image,
  /// or in a mapped file.
  std::span<const std::uint8_t> borrowed;
  std::shared_ptr<const void> owner;  ///< keeps `borrowed` alive
  bool held = false;  ///< read into memory of its own (not mapped, not a memory image's)
  /// ReadOptions::indexGzip: the file's index; the voxels stay in the file.
  std::shared_ptr<const GzipIndex> index;

  const NiftiHeader& header() const { return info.header; }
  /// All voxel bytes.
  std::span<const std::uint8_t> bytes() const { return borrowed; }
  /// Drops the voxels (once converted).
  void release() {
    borrowed = {};
    owner.reset();
    held = false;
  }
  /// Raw bytes of 3D volume `t` (0-based) of voxels in memory (not indexed).
  std::span<const std::uint8_t> volumeBytes(std::int64_t t) const;
  /// The same for any image: indexed, read (and byte-swapped) into `scratch`. Thread-safe.
  std::span<const std::uint8_t> volumeBytes(std::int64_t t,
                                            std::vector<std::uint8_t>& scratch) const;
  /// Calls `f(t, bytes)` for the volumes first..first + count − 1 in order, as volumeBytes
  /// gives them; an indexed image inflates them in one pass, each into `scratch` in turn.
  void forEachVolume(
      std::int64_t first, std::int64_t count, std::vector<std::uint8_t>& scratch,
      const std::function<void(std::int64_t, std::span<const std::uint8_t>)>& f) const;
  /// Copies the voxel bytes from `offset` (in the data, host byte order) into `out`: from
  /// memory, or read through the index. Thread-safe.
  void copyBytes(std::int64_t offset, std::span<std::uint8_t> out) const;
};

/// Reads and validates the header only (cheap; used by `boldray info`).
NiftiFileInfo readNiftiInfo(const NiftiSource& source);

/// Reads header and data. Throws an Error naming the file and field on any problem.
NiftiImage readNifti(const NiftiSource& source, const ReadOptions& options = {});

/// Converts `count` raw voxels (host byte order) to float, applying the header's scaling.
void convertToFloat(const NiftiHeader& header, std::span<const std::uint8_t> raw, float* out);

/// One channel (0 = R, 1 = G, 2 = B) of RGB24/RGBA32 voxels as float 0–255.
void convertChannelToFloat(const NiftiHeader& header, std::span<const std::uint8_t> raw,
                           int channel, float* out);

}  // namespace boldray::io
