#include "boldray/io/nifti_header.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "boldray/util/checked.h"

namespace boldray::io {
namespace {

/// Reads little- or big-endian fields from a header buffer whose length has been checked.
class FieldReader {
 public:
  FieldReader(std::span<const std::uint8_t> bytes, bool swap) : bytes_(bytes), swap_(swap) {}

  template <typename T>
  T get(std::size_t offset) const {
    std::array<std::uint8_t, sizeof(T)> raw;
    std::memcpy(raw.data(), bytes_.data() + offset, sizeof(T));
    if (swap_) std::reverse(raw.begin(), raw.end());
    return std::bit_cast<T>(raw);
  }
  std::string text(std::size_t offset, std::size_t length) const {
    const char* p = reinterpret_cast<const char*>(bytes_.data() + offset);
    return std::string(p, strnlen(p, length));
  }

 private:
  std::span<const std::uint8_t> bytes_;
  bool swap_;
};

std::int32_t readSizeofHdr(std::span<const std::uint8_t> bytes, bool swap) {
  return FieldReader(bytes, swap).get<std::int32_t>(0);
}

bool isSupported(int code) {
  switch (code) {
    case 2:
    case 4:
    case 8:
    case 16:
    case 64:
    case 256:
    case 512:
    case 768:
    case 1024:
    case 1280:
    case 32:
    case 1792:
    case 128:
    case 2304:
      return true;
    default:
      return false;
  }
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

int bytesPerVoxel(DataType type) {
  switch (type) {
    case DataType::UInt8:
    case DataType::Int8:
      return 1;
    case DataType::Int16:
    case DataType::UInt16:
      return 2;
    case DataType::Rgb24:
      return 3;
    case DataType::Int32:
    case DataType::UInt32:
    case DataType::Float32:
    case DataType::Rgba32:
      return 4;
    case DataType::Float64:
    case DataType::Int64:
    case DataType::UInt64:
    case DataType::Complex64:
      return 8;
    case DataType::Complex128:
      return 16;
  }
  return 0;
}

int bytesPerComponent(DataType type) {
  switch (type) {
    case DataType::Complex64:
      return 4;
    case DataType::Complex128:
      return 8;
    case DataType::Rgb24:
    case DataType::Rgba32:
      return 1;
    default:
      return bytesPerVoxel(type);
  }
}

std::string_view dataTypeName(DataType type) {
  switch (type) {
    case DataType::UInt8:
      return "uint8";
    case DataType::Int8:
      return "int8";
    case DataType::Int16:
      return "int16";
    case DataType::UInt16:
      return "uint16";
    case DataType::Int32:
      return "int32";
    case DataType::UInt32:
      return "uint32";
    case DataType::Float32:
      return "float32";
    case DataType::Float64:
      return "float64";
    case DataType::Int64:
      return "int64";
    case DataType::UInt64:
      return "uint64";
    case DataType::Complex64:
      return "complex64";
    case DataType::Complex128:
      return "complex128";
    case DataType::Rgb24:
      return "RGB24";
    case DataType::Rgba32:
      return "RGBA32";
  }
  return "unknown";
}

std::string dataTypeCodeName(int code) {
  if (isSupported(code)) return std::string(dataTypeName(static_cast<DataType>(code)));
  switch (code) {
    case 0:
      return "unknown (0)";
    case 1:
      return "binary (1)";
    case 32:
      return "complex64 (32)";
    case 128:
      return "RGB24 (128)";
    case 1024:
      return "int64 (1024)";
    case 1280:
      return "uint64 (1280)";
    case 1536:
      return "float128 (1536)";
    case 1792:
      return "complex128 (1792)";
    case 2048:
      return "complex256 (2048)";
    case 2304:
      return "RGBA32 (2304)";
    default:
      return "code " + std::to_string(code);
  }
}

bool NiftiHeader::scalingApplies() const {
  return std::isfinite(sclSlope) && sclSlope != 0.0;
}

double NiftiHeader::mmPerSpatialUnit() const {
  switch (xyztUnits & 0x07) {
    case 1:
      return 1000.0;  // metre
    case 3:
      return 0.001;  // micron
    default:
      return 1.0;  // mm, or unknown (read as mm, as every tool does)
  }
}

double NiftiHeader::secondsPerTimeUnit() const {
  switch (xyztUnits & 0x38) {
    case 16:
      return 0.001;  // ms
    case 24:
      return 0.000001;  // µs
    default:
      return 1.0;  // s, or unknown
  }
}

double NiftiHeader::repetitionTimeSeconds() const {
  const int time = xyztUnits & 0x38;
  if (time == 32 || time == 40 || time == 48) return 0.0;  // Hz, ppm, rad/s: not a time axis
  const double tr = pixdim[4] * secondsPerTimeUnit();
  return std::isfinite(tr) && tr > 0 ? tr : 0.0;
}

NiftiHeader parseNiftiHeader(std::span<const std::uint8_t> bytes, std::string_view fileName,
                             Warnings& warnings) {
  auto fail = [&](std::string_view field, const std::string& problem) -> void {
    throwFileError(fileName, field, problem);
  };
  auto warn = [&](std::string_view field, const std::string& problem) {
    warnings.push_back(std::string(fileName) + ": " + std::string(field) + ": " + problem);
  };

  if (bytes.size() < 348)
    fail("header",
         "truncated: " + std::to_string(bytes.size()) + " bytes, a NIfTI-1 header needs 348");

  NiftiHeader h;
  const bool hostLittle = std::endian::native == std::endian::little;
  bool swap = false;
  const std::int32_t sizeNative = readSizeofHdr(bytes, false);
  const std::int32_t sizeSwapped = readSizeofHdr(bytes, true);
  if (sizeNative == 348 || sizeNative == 540) {
    h.version = sizeNative == 348 ? 1 : 2;
  } else if (sizeSwapped == 348 || sizeSwapped == 540) {
    h.version = sizeSwapped == 348 ? 1 : 2;
    swap = true;
  } else {
    fail("sizeof_hdr", std::to_string(sizeNative) +
                           " is neither 348 (NIfTI-1) nor 540 (NIfTI-2) in either byte order: "
                           "not a NIfTI file");
  }
  h.bigEndian = hostLittle == swap;
  if (h.version == 2 && bytes.size() < 540)
    fail("header",
         "truncated: " + std::to_string(bytes.size()) + " bytes, a NIfTI-2 header needs 540");
  const FieldReader r(bytes, swap);

  // Magic: decides single file vs header/image pair, independent of the file name.
  if (h.version == 1) {
    const std::string magic = r.text(344, 4);
    if (magic == "n+1") {
      h.singleFile = true;
    } else if (magic == "ni1") {
      h.singleFile = false;
    } else {
      fail("magic", "'" + magic + "' is not 'n+1' or 'ni1' (Analyze 7.5 files are not supported)");
    }
  } else {
    static constexpr std::uint8_t kTail[4] = {'\r', '\n', 0x1a, '\n'};
    const std::string magic = r.text(4, 4);
    if ((magic != "n+2" && magic != "ni2") || std::memcmp(bytes.data() + 8, kTail, 4) != 0)
      fail("magic",
           "'" + magic + "' is not a valid NIfTI-2 magic ('n+2' or 'ni2' + \\r\\n\\032\\n)");
    h.singleFile = magic == "n+2";
  }

  // Fields in their version's layout.
  int datatypeCode = 0;
  double voxOffsetRaw = 0;
  if (h.version == 1) {
    for (int i = 0; i < 8; ++i) h.dim[i] = r.get<std::int16_t>(40 + 2 * i);
    for (int i = 0; i < 8; ++i) h.pixdim[i] = r.get<float>(76 + 4 * i);
    datatypeCode = r.get<std::int16_t>(70);
    h.bitpix = r.get<std::int16_t>(72);
    voxOffsetRaw = r.get<float>(108);
    h.sclSlope = r.get<float>(112);
    h.sclInter = r.get<float>(116);
    h.xyztUnits = static_cast<std::uint8_t>(r.get<std::int8_t>(123));
    h.calMax = r.get<float>(124);
    h.calMin = r.get<float>(128);
    h.toffset = r.get<float>(136);
    h.descrip = r.text(148, 80);
    h.qformCode = r.get<std::int16_t>(252);
    h.sformCode = r.get<std::int16_t>(254);
    for (int i = 0; i < 3; ++i) h.quatern[i] = r.get<float>(256 + 4 * i);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = r.get<float>(268 + 4 * i);
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 4; ++c) h.srow[row][c] = r.get<float>(280 + 16 * row + 4 * c);
    h.intentCode = r.get<std::int16_t>(68);
  } else {
    for (int i = 0; i < 8; ++i) h.dim[i] = r.get<std::int64_t>(16 + 8 * i);
    for (int i = 0; i < 8; ++i) h.pixdim[i] = r.get<double>(104 + 8 * i);
    datatypeCode = r.get<std::int16_t>(12);
    h.bitpix = r.get<std::int16_t>(14);
    const auto off = r.get<std::int64_t>(168);
    voxOffsetRaw = static_cast<double>(off);
    h.sclSlope = r.get<double>(176);
    h.sclInter = r.get<double>(184);
    h.calMax = r.get<double>(192);
    h.calMin = r.get<double>(200);
    h.toffset = r.get<double>(216);
    h.descrip = r.text(240, 80);
    h.qformCode = r.get<std::int32_t>(344);
    h.sformCode = r.get<std::int32_t>(348);
    for (int i = 0; i < 3; ++i) h.quatern[i] = r.get<double>(352 + 8 * i);
    for (int i = 0; i < 3; ++i) h.qoffset[i] = r.get<double>(376 + 8 * i);
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 4; ++c) h.srow[row][c] = r.get<double>(400 + 32 * row + 8 * c);
    h.xyztUnits = r.get<std::int32_t>(500);
    h.intentCode = r.get<std::int32_t>(504);
  }

  // CIFTI (intent codes 3000–3099) reuses the NIfTI-2 container for non-volume data.
  if (h.intentCode >= 3000 && h.intentCode <= 3099)
    fail("intent_code", std::to_string(h.intentCode) +
                            " marks a CIFTI file (connectivity / dense data), not a volume");

  // Dimensions: every size is checked before anything is allocated from it.
  const std::int64_t ndim = h.dim[0];
  if (ndim < 1 || ndim > 7)
    fail("dim[0]", std::to_string(ndim) + " is outside 1..7 (the number of dimensions)");
  for (int i = 1; i <= ndim; ++i)
    if (h.dim[i] < 1)
      fail("dim[" + std::to_string(i) + "]", std::to_string(h.dim[i]) + " must be at least 1");
  for (int i = static_cast<int>(ndim) + 1; i < 8; ++i) h.dim[i] = 1;
  for (int i = 5; i <= ndim; ++i)
    if (h.dim[i] != 1)
      fail("dim[" + std::to_string(i) + "]",
           std::to_string(h.dim[i]) + ": images with more than 4 dimensions are not supported");

  if (!isSupported(datatypeCode))
    fail("datatype", dataTypeCodeName(datatypeCode) +
                         " is not supported (supported: uint8, int8, int16, uint16, int32, uint32, "
                         "int64, uint64, float32, float64, complex64/128 as magnitude, "
                         "RGB24/RGBA32)");
  h.datatype = static_cast<DataType>(datatypeCode);
  switch (h.datatype) {
    case DataType::Complex64:
    case DataType::Complex128:
      warn("datatype", std::string(dataTypeName(h.datatype)) + ": showing the magnitude");
      break;
    case DataType::Rgb24:
    case DataType::Rgba32:
      warn("datatype",
           std::string(dataTypeName(h.datatype)) +
               ": colour data; its luminance (0.299 R + 0.587 G + 0.114 B) is the intensity for "
               "windows and opacity, the voxel colours colour the anatomy");
      break;
    default:
      break;
  }
  if (h.bitpix != 8 * bytesPerVoxel(h.datatype))
    warn("bitpix", std::to_string(h.bitpix) + " does not match datatype " +
                       std::string(dataTypeName(h.datatype)) + "; using the datatype");

  std::optional<std::int64_t> voxels = 1;
  for (int i = 1; i <= 3 && voxels; ++i) voxels = checkedMul(*voxels, h.dim[i]);
  std::optional<std::int64_t> volumes = 1;
  for (int i = 4; i <= 7 && volumes; ++i) volumes = checkedMul(*volumes, h.dim[i]);
  std::optional<std::int64_t> total;
  if (voxels && volumes) total = checkedMul(*voxels, *volumes);
  if (total) total = checkedMul(*total, bytesPerVoxel(h.datatype));
  if (!total) fail("dim", "the product of the dimensions overflows 64 bits");
  h.voxelsPerVolume = *voxels;
  h.volumes = *volumes;
  h.dataBytes = *total;

  // Data offset.
  const std::int64_t minOffset = h.singleFile ? (h.version == 1 ? 348 : 540) : 0;
  if (!std::isfinite(voxOffsetRaw) || voxOffsetRaw < 0 ||
      voxOffsetRaw != std::floor(voxOffsetRaw) || voxOffsetRaw > 9.0e15)
    fail("vox_offset", number(voxOffsetRaw) + " is not a non-negative whole number of bytes");
  h.voxOffset = static_cast<std::int64_t>(voxOffsetRaw);
  if (h.voxOffset < minOffset)
    fail("vox_offset", std::to_string(h.voxOffset) + " lies inside the header (must be >= " +
                           std::to_string(minOffset) + ")");
  if (!checkedAdd(h.voxOffset, h.dataBytes))
    fail("vox_offset", "offset plus data size overflows 64 bits");

  // Spacing: bad values are repaired (|pixdim|, or 1), as nibabel does, with a warning.
  for (int i = 1; i <= 3; ++i) {
    double& p = h.pixdim[i];
    const std::string field = "pixdim[" + std::to_string(i) + "]";
    if (!std::isfinite(p) || p == 0) {
      warn(field, number(p) + " is not a usable voxel size; using 1");
      p = 1.0;
    } else if (p < 0) {
      warn(field, number(p) + " is negative; using " + number(-p));
      p = -p;
    }
  }
  if (h.pixdim[0] != 1.0 && h.pixdim[0] != -1.0) h.pixdim[0] = 1.0;  // qfac: nibabel's repair
  if (h.dim[4] > 1) {
    const double tr = h.pixdim[4] * h.secondsPerTimeUnit();
    if (!std::isfinite(tr) || tr <= 0)
      warn("pixdim[4]", "repetition time " + number(h.pixdim[4]) +
                            " is not positive; "
                            "playback at real time is unavailable");
    else if (tr > 100)
      warn("pixdim[4]", "repetition time " + number(tr) +
                            " s is implausible for fMRI; check "
                            "the time unit in xyzt_units");
  }

  // Scaling.
  if (h.sclSlope != 0 && !std::isfinite(h.sclSlope))
    warn("scl_slope", number(h.sclSlope) + " is not finite: no scaling applied");
  if (h.scalingApplies() && !std::isfinite(h.sclInter)) {
    warn("scl_inter", number(h.sclInter) + " is not finite: no scaling applied");
    h.sclSlope = 0;
  }
  if (h.datatype == DataType::Rgb24 || h.datatype == DataType::Rgba32)
    h.sclSlope = 0;  // the standard does not scale colour data

  // Units: unknown codes are read as mm and seconds, with a warning.
  const int space = h.xyztUnits & 0x07, time = h.xyztUnits & 0x38;
  if (space > 3)
    warn("xyzt_units", "spatial unit code " + std::to_string(space) + " is unknown; reading mm");
  if (time == 32 || time == 40 || time == 48)
    warn("xyzt_units", "the 4th dimension is not time (unit code " + std::to_string(time) +
                           "); no repetition time");
  else if (time != 0 && time != 8 && time != 16 && time != 24)
    warn("xyzt_units", "time unit code " + std::to_string(time) + " is unknown; reading seconds");
  if (!h.scalingApplies()) h.sclInter = 0;

  // Transform codes: out-of-range codes mean "no transform".
  auto checkCode = [&](int& code, const char* field) {
    if (code < 0 || code > 5) {
      warn(field, std::to_string(code) + " is outside 0..5; ignoring that transform");
      code = 0;
    }
  };
  checkCode(h.qformCode, "qform_code");
  checkCode(h.sformCode, "sform_code");
  return h;
}

void checkExtensions(std::span<const std::uint8_t> bytes, const NiftiHeader& h,
                     std::string_view fileName, Warnings& warnings) {
  const std::size_t headerSize = h.version == 1 ? 348 : 540;
  const std::size_t end =
      h.singleFile ? std::min<std::size_t>(bytes.size(), static_cast<std::size_t>(h.voxOffset))
                   : bytes.size();
  // The 4-byte "extender" after the header says whether extensions follow.
  if (end < headerSize + 4 || bytes[headerSize] == 0) return;
  const bool swap = h.bigEndian != (std::endian::native == std::endian::big);
  const FieldReader r(bytes, swap);
  std::size_t pos = headerSize + 4;
  while (pos + 8 <= end) {
    const auto size = r.get<std::int32_t>(pos);
    const auto code = r.get<std::int32_t>(pos + 4);
    if (size < 16 || size % 16 != 0 || pos + static_cast<std::size_t>(size) > end) {
      warnings.push_back(std::string(fileName) + ": extension at byte " + std::to_string(pos) +
                         ": size " + std::to_string(size) +
                         " is not a multiple of 16 inside the header space; ignoring the rest");
      return;
    }
    if (code == kCiftiExtensionCode)
      throwFileError(fileName, "extension",
                     "is a CIFTI file (extension code 32): surfaces and matrices, not a volume");
    pos += static_cast<std::size_t>(size);
  }
}

}  // namespace boldray::io
