#pragma once
// The NIfTI-1 / NIfTI-2 header: parsed and validated by our own code (not libnifti, whose
// Debian 12 build writes out of bounds on crafted NIfTI-2 headers, nifti_clib #195).
// Every field that sizes an allocation is checked here, before any voxel is read.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "boldray/util/error.h"

namespace boldray::io {

/// NIfTI datatype codes that boldray reads.
enum class DataType : std::int16_t {
  UInt8 = 2,
  Int16 = 4,
  Int32 = 8,
  Float32 = 16,
  Float64 = 64,
  Int8 = 256,
  UInt16 = 512,
  UInt32 = 768,
  Int64 = 1024,
  UInt64 = 1280,
  Complex64 = 32,     ///< read as magnitude |re + i·im|
  Complex128 = 1792,  ///< read as magnitude
  Rgb24 = 128,        ///< read as luminance (0.299 R + 0.587 G + 0.114 B)
  Rgba32 = 2304,      ///< read as luminance, alpha ignored
};

/// How boldray reads a datatype's voxels.
enum class DataKind { Integer, Float, Complex, Colour };

/// Everything boldray knows of one NIfTI datatype code: the one table (nifti_header.cpp) that
/// sizes, names, validation and conversion read. Adding a datatype is a row there, an enum
/// value above and its conversion in nifti_reader.cpp's `convertToFloat`.
struct DataTypeInfo {
  int code = 0;
  const char* name = "";   ///< as nibabel names it ("int16", "RGB24", …)
  bool supported = false;  ///< false: known only to name it in an error
  int bytesPerVoxel = 0;
  int bytesPerComponent = 0;  ///< of one byte-swapped component (complex: 2, RGB: 3 bytes)
  DataKind kind = DataKind::Integer;
  bool fitsInt16 = false;  ///< every value is an int16 as it is (bricks need no range pass)
};
/// The row of `code`; null for a code NIfTI does not define.
const DataTypeInfo* dataTypeInfo(int code);
/// The row of a supported datatype.
const DataTypeInfo& dataTypeInfo(DataType type);

/// Bytes per voxel of a supported datatype.
int bytesPerVoxel(DataType type);
/// Bytes of one byte-swapped component (a complex voxel has two, RGB three of one byte).
int bytesPerComponent(DataType type);
/// "int16", "float32", … as nibabel names them.
std::string_view dataTypeName(DataType type);
/// Name of any NIfTI datatype code, supported or not ("complex64", "RGB24", …).
std::string dataTypeCodeName(int code);

/// The header fields boldray uses, widened to NIfTI-2 types; values as stored in the file
/// (units not yet converted), byte order already corrected.
struct NiftiHeader {
  int version = 1;                    ///< 1 or 2
  bool singleFile = true;             ///< `n+1`/`n+2` (data in the same file) vs `ni1`/`ni2`
  bool bigEndian = false;             ///< byte order of the file
  std::array<std::int64_t, 8> dim{};  ///< dim[0] = number of dimensions
  DataType datatype = DataType::UInt8;
  int bitpix = 0;
  std::array<double, 8> pixdim{};               ///< pixdim[0] = qfac, [1..3] spacing, [4] TR
  std::int64_t voxOffset = 0;                   ///< byte offset of the data in the data file
  double sclSlope = 0, sclInter = 0;            ///< as stored (see `scalingApplies`)
  double calMin = 0, calMax = 0;                ///< display range suggested by the writer
  double toffset = 0;                           ///< time of the first volume, in header time units
  int qformCode = 0, sformCode = 0;             ///< after validation: out-of-range codes are 0
  std::array<double, 3> quatern{};              ///< b, c, d
  std::array<double, 3> qoffset{};              ///< x, y, z
  std::array<std::array<double, 4>, 3> srow{};  ///< sform rows x, y, z
  int xyztUnits = 0;
  int intentCode = 0;
  std::string descrip;

  /// Voxels per 3D volume (dim[1]·dim[2]·dim[3]).
  std::int64_t voxelsPerVolume = 0;
  /// Number of 3D volumes (product of dim[4..7]).
  std::int64_t volumes = 0;
  /// Bytes of voxel data declared by the header (checked product).
  std::int64_t dataBytes = 0;

  /// True when the data are scaled: slope finite and non-zero.
  bool scalingApplies() const;
  /// Factor from the header's spatial unit to millimetres (1 when unknown).
  double mmPerSpatialUnit() const;
  /// Factor from the header's time unit to seconds (1 when unknown).
  double secondsPerTimeUnit() const;
  /// Repetition time in seconds (pixdim[4] converted), 0 when not given.
  double repetitionTimeSeconds() const;
};

/// Size in bytes of the fixed NIfTI-2 header, the most `parseNiftiHeader` ever needs.
inline constexpr std::size_t kMaxHeaderBytes = 540;

/// Parses and validates a header from the first bytes of a (decompressed) file.
/// Throws an Error "FILE: FIELD: problem" on anything that cannot be read safely;
/// recoverable oddities are appended to `warnings`.
NiftiHeader parseNiftiHeader(std::span<const std::uint8_t> bytes, std::string_view fileName,
                             Warnings& warnings);

/// Extension codes with a meaning for boldray.
inline constexpr int kCiftiExtensionCode = 32;

/// Walks the header extensions in `bytes` (the file from byte 0; for a single file up to
/// vox_offset). Malformed extensions are skipped with a warning — the data start at vox_offset
/// regardless. A CIFTI extension throws: CIFTI files are surfaces and matrices, not volumes.
void checkExtensions(std::span<const std::uint8_t> bytes, const NiftiHeader& header,
                     std::string_view fileName, Warnings& warnings);

}  // namespace boldray::io
