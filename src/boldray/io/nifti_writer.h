#pragma once
// Writing NIfTI-1/-2 files: used by `boldray synth` and by tests that build fixtures at test time.

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "boldray/io/nifti_header.h"
#include "boldray/util/math.h"

namespace boldray::io {

/// What to write. The same `worldFromVoxel` (mm) goes into sform and qform.
struct NiftiWriteSpec {
  int version = 1;
  bool bigEndian = false;
  bool singleFile = true;          ///< false: `ni1` header for a .hdr/.img pair
  std::vector<std::int64_t> dims;  ///< 1 to 7 sizes
  DataType datatype = DataType::Int16;
  Mat4 worldFromVoxel = Mat4::identity();
  int qformCode = 1, sformCode = 1;
  double repetitionTimeSeconds = 0;  ///< pixdim[4]
  double sclSlope = 0, sclInter = 0;
  double calMin = 0, calMax = 0;
  int xyztUnits = 2 | 8;  ///< mm and seconds
  std::string description;
};

/// The header (with the 4-byte extension flag) followed, for a single file, by the data.
/// `voxels` are in host byte order; they are swapped when `bigEndian` differs from the host.
std::vector<std::uint8_t> encodeNifti(const NiftiWriteSpec& spec,
                                      std::span<const std::uint8_t> voxels);

/// gzip-compresses a buffer (one member).
std::vector<std::uint8_t> gzipCompress(std::span<const std::uint8_t> bytes, int level = 6);

/// Writes a single-file image; gzip-compressed when `path` ends in `.gz`. Atomic (temp + rename).
void writeNifti(const std::string& path, const NiftiWriteSpec& spec,
                std::span<const std::uint8_t> voxels);

/// Writes a single-file image piece by piece, for runs too large to hold (synth's real-size
/// shapes): one gzip member when `path` ends in `.gz`, as nibabel writes them. The file appears
/// under its name only at `commit`, once every declared byte was given; until then it is a
/// temporary file, removed if the writer is destroyed first.
class NiftiStreamWriter {
 public:
  NiftiStreamWriter(std::string path, const NiftiWriteSpec& spec, int gzipLevel = 1);
  ~NiftiStreamWriter();
  NiftiStreamWriter(const NiftiStreamWriter&) = delete;
  NiftiStreamWriter& operator=(const NiftiStreamWriter&) = delete;

  /// The next voxels, in host byte order (a little-endian spec only).
  void append(std::span<const std::uint8_t> voxels);
  /// Checks that the data are complete, closes and renames the file into place.
  void commit();

 private:
  void write(std::span<const std::uint8_t> bytes);
  std::string path_, tmp_;
  void* gz_ = nullptr;          // gzFile when compressing
  std::FILE* plain_ = nullptr;  // else
  std::int64_t remaining_ = 0;
};

}  // namespace boldray::io
