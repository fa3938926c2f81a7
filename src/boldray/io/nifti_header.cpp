#include "boldray/io/nifti_header.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "boldray/util/bit_cast.h"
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
    return bitCast<T>(raw);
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

/// NIfTI-1's datatype codes (nifti1.h), those boldray reads and those it only names.
constexpr DataTypeInfo kDataTypes[] = {
    // code, name, supported, bytes per voxel, per component, kind, fits int16
    {2, "uint8", true, 1, 1, DataKind::Integer, true},
    {4, "int16", true, 2, 2, DataKind::Integer, true},
    {8, "int32", true, 4, 4, DataKind::Integer, false},
    {16, "float32", true, 4, 4, DataKind::Float, false},
    {64, "float64", true, 8, 8, DataKind::Float, false},
    {256, "int8", true, 1, 1, DataKind::Integer, true},
    {512, "uint16", true, 2, 2, DataKind::Integer, false},
    {768, "uint32", true, 4, 4, DataKind::Integer, false},
    {1024, "int64", true, 8, 8, DataKind::Integer, false},
    {1280, "uint64", true, 8, 8, DataKind::Integer, false},
    {32, "complex64", true, 8, 4, DataKind::Complex, false},
    {1792, "complex128", true, 16, 8, DataKind::Complex, false},
    {128, "RGB24", true, 3, 1, DataKind::Colour, false},
    {2304, "RGBA32", true, 4, 1, DataKind::Colour, false},
    {0, "unknown", false, 0, 0, DataKind::Integer, false},
    {1, "binary", false, 0, 0, DataKind::Integer, false},
    {1536, "float128", false, 16, 16, DataKind::Float, false},
    {2048, "complex256", false, 32, 16, DataKind::Complex, false},
};

/// The supported names for an error, from the table.
std::string supportedNames() {
  std::string names;
  for (const DataTypeInfo& info : kDataTypes)
    if (info.supported) names += (names.empty() ? "" : ", ") + std::string(info.name);
  return names;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

const DataTypeInfo* dataTypeInfo(int code) {
  for (const DataTypeInfo& info : kDataTypes)
    if (info.code == code) return &info;
  return nullptr;
}

const DataTypeInfo& dataTypeInfo(DataType type) {
  const DataTypeInfo* info = dataTypeInfo(static_cast<int>(type));
  if (!info || !info->supported)
    throw Error("datatype " + std::to_string(static_cast<int>(type)) + " is not supported");
  return *info;
}

namespace {

bool isSupported(int code) {
  const DataTypeInfo* info = dataTypeInfo(code);
  return info && info->supported;
}

}  // namespace

int bytesPerVoxel(DataType type) {
  return dataTypeInfo(type).bytesPerVoxel;
}

int bytesPerComponent(DataType type) {
  return dataTypeInfo(type).bytesPerComponent;
}

std::string_view dataTypeName(DataType type) {
  return dataTypeInfo(type).name;
}

std::string dataTypeCodeName(int code) {
  if (isSupported(code)) return dataTypeInfo(code)->name;
  if (const DataTypeInfo* info = dataTypeInfo(code))
    return std::string(info->name) + " (" + std::to_string(code) + ")";
  return "code " + std::to_string(code);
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
    fail("datatype", dataTypeCodeName(datatypeCode) + " is not supported (supported: " +
                         supportedNames() + "; complex as magnitude, RGB as luminance)");
  h.datatype = static_cast<DataType>(datatypeCode);
  const DataKind kind = dataTypeInfo(h.datatype).kind;
  if (kind == DataKind::Complex)
    warn("datatype", std::string(dataTypeName(h.datatype)) + ": showing the magnitude");
  if (kind == DataKind::Colour)
    warn("datatype",
         std::string(dataTypeName(h.datatype)) +
             ": colour data; its luminance (0.299 R + 0.587 G + 0.114 B) is the intensity for "
             "windows and opacity, the voxel colours colour the anatomy");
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
