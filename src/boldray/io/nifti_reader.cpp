#include "boldray/io/nifti_reader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <type_traits>

#include "boldray/io/file_bytes.h"
#include "boldray/util/bulk_memory.h"

namespace boldray::io {
namespace {

/// Deflate's largest compression ratio (RFC 1951: a 258-byte match in about 2 bits).
constexpr std::int64_t kMaxDeflateRatio = 1032;

bool endsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// For a pair, the other file: `x.hdr` → `x.img` (or `x.img.gz`), and back.
std::string siblingPath(const std::string& path, bool wantImage) {
  std::string stem = path;
  for (std::string_view ext : {".gz", ".hdr", ".img", ".nii"})
    if (endsWith(stem, ext)) stem.resize(stem.size() - ext.size());
  const std::string base = stem + (wantImage ? ".img" : ".hdr");
  if (fileExists(base)) return base;
  if (fileExists(base + ".gz")) return base + ".gz";
  return base;
}

template <typename T>
void convertTyped(std::span<const std::uint8_t> raw, float* out, bool scaled, double slope,
                  double inter) {
  const std::size_t n = raw.size() / sizeof(T);
  const auto at = [&](std::size_t i) {
    T v;
    std::memcpy(&v, raw.data() + i * sizeof(T), sizeof(T));
    return v;
  };
  if (scaled) {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = static_cast<float>(static_cast<double>(at(i)) * slope + inter);
  } else if constexpr (sizeof(T) < 8 || std::is_floating_point_v<T>) {
    // Rounded once either way (the value is exact in double), and a loop without the branch
    // and the detour through double vectorizes: time points are converted by the thousand.
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(at(i));
  } else {  // a 64-bit integer is rounded to double first, then to float
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(static_cast<double>(at(i)));
  }
}

/// Magnitude of complex voxels (re, im pairs), as FSL and nibabel viewers show them.
template <typename T>
void convertComplex(std::span<const std::uint8_t> raw, float* out, bool scaled, double slope,
                    double inter) {
  const std::size_t n = raw.size() / (2 * sizeof(T));
  for (std::size_t i = 0; i < n; ++i) {
    T z[2];
    std::memcpy(z, raw.data() + i * sizeof z, sizeof z);
    const double magnitude = std::hypot(static_cast<double>(z[0]), static_cast<double>(z[1]));
    out[i] = static_cast<float>(scaled ? magnitude * slope + inter : magnitude);
  }
}

/// Luminance of RGB(A) voxels (Rec. 601 weights), alpha ignored.
void convertColour(std::span<const std::uint8_t> raw, float* out, std::size_t width) {
  const std::size_t n = raw.size() / width;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = raw.data() + i * width;
    out[i] = static_cast<float>(0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]);
  }
}

void swapBytes(std::span<std::uint8_t> data, int width) {
  if (width == 1) return;
  for (std::size_t i = 0; i + width <= data.size(); i += width)
    std::reverse(data.begin() + i, data.begin() + i + width);
}

/// Whole voxels of `h`'s data, from the file's byte order into the host's.
void toHostOrder(const NiftiHeader& h, std::span<std::uint8_t> voxels) {
  if (h.bigEndian != (std::endian::native == std::endian::big))
    swapBytes(voxels, bytesPerComponent(h.datatype));
}

}  // namespace

std::span<const std::uint8_t> NiftiImage::volumeBytes(std::int64_t t) const {
  const std::int64_t size = info.header.voxelsPerVolume * bytesPerVoxel(info.header.datatype);
  return bytes().subspan(static_cast<std::size_t>(t * size), static_cast<std::size_t>(size));
}

std::span<const std::uint8_t> NiftiImage::volumeBytes(std::int64_t t,
                                                      std::vector<std::uint8_t>& scratch) const {
  if (!index) return volumeBytes(t);
  const std::int64_t size = info.header.voxelsPerVolume * bytesPerVoxel(info.header.datatype);
  scratch.resize(static_cast<std::size_t>(size));
  copyBytes(t * size, scratch);
  return scratch;
}

void NiftiImage::forEachVolume(
    std::int64_t first, std::int64_t count, std::vector<std::uint8_t>& scratch,
    const std::function<void(std::int64_t, std::span<const std::uint8_t>)>& f) const {
  if (!index) {
    for (std::int64_t t = first; t < first + count; ++t) f(t, volumeBytes(t));
    return;
  }
  const NiftiHeader& h = info.header;
  const std::int64_t size = h.voxelsPerVolume * bytesPerVoxel(h.datatype);
  scratch.resize(static_cast<std::size_t>(size));
  index->readPieces(h.voxOffset + first * size, scratch, count, [&](std::int64_t k) {
    toHostOrder(h, scratch);
    f(first + k, scratch);
  });
}

void NiftiImage::copyBytes(std::int64_t offset, std::span<std::uint8_t> out) const {
  if (!index) {
    const auto kept = bytes().subspan(static_cast<std::size_t>(offset), out.size());
    std::copy(kept.begin(), kept.end(), out.begin());
    return;
  }
  const NiftiHeader& h = info.header;
  index->read(h.voxOffset + offset, out);
  toHostOrder(h, out);  // whole voxels, so the swap lines up with the components
}

namespace {

NiftiFileInfo memoryImageInfo(const NiftiMemoryImage& m) {
  NiftiFileInfo info;
  info.headerPath = info.dataPath = m.name;
  info.header = parseNiftiHeader(m.header, m.name, info.warnings);
  if (static_cast<std::int64_t>(m.voxels.size()) != info.header.dataBytes)
    throwFileError(m.name, "data",
                   "holds " + std::to_string(m.voxels.size()) + " bytes, the header declares " +
                       std::to_string(info.header.dataBytes));
  return info;
}

/// A gzip file of C bytes inflates to at most 1032·C (deflate's largest ratio): a header that
/// declares more (a lying vox_offset or dim) is refused before anything is inflated.
void checkGzipBound(const NiftiFileInfo& info) {
  const NiftiHeader& h = info.header;
  std::error_code ec;
  const auto compressed = static_cast<std::int64_t>(std::filesystem::file_size(info.dataPath, ec));
  if (ec) return;  // read errors are reported by the read itself
  const std::int64_t most = compressed * kMaxDeflateRatio + std::int64_t{kMaxHeaderBytes};
  const std::string bound =
      std::to_string(compressed) + " compressed bytes inflate to at most " + std::to_string(most);
  if (h.voxOffset > most)
    throwFileError(info.dataPath, "vox_offset",
                   std::to_string(h.voxOffset) + " is past the end of the data: " + bound);
  if (h.voxOffset + h.dataBytes > most)
    throwFileError(info.dataPath, "data",
                   "the header declares " + std::to_string(h.dataBytes) + " bytes from byte " +
                       std::to_string(h.voxOffset) + ", but " + bound +
                       " (the file is truncated or its header is wrong)");
}

}  // namespace

NiftiFileInfo readNiftiInfo(const NiftiSource& source) {
  if (source.memory) return memoryImageInfo(*source.memory);
  const std::string& path = source.path;
  NiftiFileInfo info;
  info.headerPath = path;
  std::vector<std::uint8_t> prefix = readPrefix(path, kMaxHeaderBytes);
  // A `.img` named on the command line: its header lives beside it.
  const bool looksLikeImage = endsWith(path, ".img") || endsWith(path, ".img.gz");
  if (looksLikeImage) {
    Warnings ignored;
    bool parses = true;
    try {
      parseNiftiHeader(prefix, path, ignored);
    } catch (const Error&) {
      parses = false;
    }
    if (!parses) {
      info.headerPath = siblingPath(path, false);
      if (!fileExists(info.headerPath))
        throwFileError(
            path, "",
            "an image file of a pair, but its header " + info.headerPath + " does not exist");
      prefix = readPrefix(info.headerPath, kMaxHeaderBytes);
    }
  }
  info.header = parseNiftiHeader(prefix, info.headerPath, info.warnings);
  const NiftiHeader& h = info.header;
  if (!h.singleFile && (endsWith(info.headerPath, ".nii") || endsWith(info.headerPath, ".nii.gz")))
    throwFileError(info.headerPath, "magic",
                   "'ni1'/'ni2' says the voxels are in a separate .img file, but this is a "
                   "single .nii file (corrupt or mislabelled)");
  // Extensions live between the header and the data (or after a pair's header).
  constexpr std::size_t kExtensionScanBytes = std::size_t{1} << 20;
  const std::size_t scan =
      h.singleFile
          ? std::min<std::size_t>(static_cast<std::size_t>(h.voxOffset), kExtensionScanBytes)
          : kExtensionScanBytes;
  if (scan > prefix.size()) prefix = readPrefix(info.headerPath, scan);
  checkExtensions(prefix, h, info.headerPath, info.warnings);
  if (info.header.singleFile) {
    info.dataPath = info.headerPath;
  } else {
    info.dataPath = looksLikeImage ? path : siblingPath(info.headerPath, true);
    if (!fileExists(info.dataPath))
      throwFileError(
          info.headerPath, "magic",
          "header of a .hdr/.img pair, but the image file " + info.dataPath + " does not exist");
  }
  // The declared data must fit in the file; cheap to know for uncompressed files (gzip files:
  // `checkGzipBound` when they are read).
  if (!isGzipFile(info.dataPath)) {
    std::error_code ec;
    const auto size = static_cast<std::int64_t>(std::filesystem::file_size(info.dataPath, ec));
    if (!ec && size < h.voxOffset + h.dataBytes)
      throwTruncated(info.dataPath, "data", h.voxOffset, h.dataBytes, size);
  }
  return info;
}

NiftiImage readNifti(const NiftiSource& source, const ReadOptions& options) {
  NiftiImage image;
  image.info = readNiftiInfo(source);
  const NiftiHeader& h = image.info.header;
  const bool hostBig = std::endian::native == std::endian::big;
  // Voxels read or swapped go into a buffer of their own, kept by `owner`.
  const auto ownBuffer = [&](std::int64_t bytes) {
    auto buffer = std::make_shared<BulkBytes>(static_cast<std::size_t>(bytes));
    image.owner = buffer;
    image.held = true;
    return buffer;
  };
  if (source.memory) {
    if (h.bigEndian == hostBig) {  // used where it is
      image.borrowed = source.memory->voxels;
      image.owner = source.memory->owner;
    } else {
      const auto buffer = ownBuffer(static_cast<std::int64_t>(source.memory->voxels.size()));
      std::copy(source.memory->voxels.begin(), source.memory->voxels.end(), buffer->data());
      swapBytes({buffer->data(), buffer->size}, bytesPerComponent(h.datatype));
      image.borrowed = {buffer->data(), buffer->size};
    }
    return image;
  }
  // Checked where voxels would be allocated: a mapped or indexed file allocates none.
  const auto checkCap = [&] {
    if (h.dataBytes > options.maxDataBytes)
      throwFileError(image.info.headerPath, "dim",
                     "declares " + std::to_string(h.dataBytes) +
                         " bytes of voxel data, more than the memory cap of " +
                         std::to_string(options.maxDataBytes) + " bytes");
  };
  const bool gzip = isGzipFile(image.info.dataPath);
  if (gzip && !options.indexGzip) checkCap();  // before anything is inflated
  if (gzip) checkGzipBound(image.info);
  if (gzip && options.indexGzip) {
    // An access point about every time point (one volume's bytes, within 256 KiB..4 MiB): a
    // read inflates at most that much it does not want, so going through the run costs about
    // two inflations of it, not one per access point per time point; 32 KiB each (an HCP run:
    // ~38 MB, dataset 1: 3 MB).
    const std::int64_t volumeBytes = h.dataBytes / std::max<std::int64_t>(1, h.volumes);
    const std::int64_t span =
        std::clamp<std::int64_t>(volumeBytes, std::int64_t{256} << 10, std::int64_t{4} << 20);
    image.index = GzipIndex::build(image.info.dataPath, h.voxOffset + h.dataBytes, span, "data");
    if (image.index && image.index->size() < h.voxOffset + h.dataBytes)
      throwTruncated(image.info.dataPath, "data", h.voxOffset, h.dataBytes, image.index->size());
    if (image.index) return image;
    // Several gzip members (pigz): read whole below.
  }

  // Headers and extensions up to this size are inflated with the data in one pass; a larger
  // vox_offset is streamed past (never allocated: a hostile header may say 3.8e11).
  constexpr std::int64_t kInlineOffsetBytes = std::int64_t{1} << 20;
  std::span<std::uint8_t> voxels;
  if (gzip && h.voxOffset <= kInlineOffsetBytes) {
    // Header and data in one pass, into one buffer: the voxels start at vox_offset in it (no
    // second buffer, no move).
    checkCap();
    const auto buffer = ownBuffer(h.voxOffset + h.dataBytes);
    readGzipPrefix(image.info.dataPath, {buffer->data(), buffer->size}, "data");
    voxels = {buffer->data() + h.voxOffset, static_cast<std::size_t>(h.dataBytes)};
  } else {
    if (!gzip && options.mapUncompressed && h.bigEndian == hostBig && h.dataBytes > 0) {
      // Used where it lies in the file; a file too short for its header is read below, which
      // names the field.
      const auto mapped = mapFile(image.info.dataPath);
      if (mapped && std::int64_t(mapped->size) >= h.voxOffset + h.dataBytes) {
        image.borrowed = {mapped->data + h.voxOffset, static_cast<std::size_t>(h.dataBytes)};
        image.owner = mapped;
        return image;
      }
    }
    checkCap();
    const auto buffer = ownBuffer(h.dataBytes);
    voxels = {buffer->data(), buffer->size};
    readExact(image.info.dataPath, h.voxOffset, voxels, "data", "vox_offset");
  }
  toHostOrder(h, voxels);
  image.borrowed = voxels;
  return image;
}

void convertToFloat(const NiftiHeader& h, std::span<const std::uint8_t> raw, float* out) {
  const bool s = h.scalingApplies();
  const double m = h.sclSlope, b = h.sclInter;
  switch (h.datatype) {
    case DataType::UInt8:
      return convertTyped<std::uint8_t>(raw, out, s, m, b);
    case DataType::Int8:
      return convertTyped<std::int8_t>(raw, out, s, m, b);
    case DataType::Int16:
      return convertTyped<std::int16_t>(raw, out, s, m, b);
    case DataType::UInt16:
      return convertTyped<std::uint16_t>(raw, out, s, m, b);
    case DataType::Int32:
      return convertTyped<std::int32_t>(raw, out, s, m, b);
    case DataType::UInt32:
      return convertTyped<std::uint32_t>(raw, out, s, m, b);
    case DataType::Int64:
      return convertTyped<std::int64_t>(raw, out, s, m, b);
    case DataType::UInt64:
      return convertTyped<std::uint64_t>(raw, out, s, m, b);
    case DataType::Float32:
      return convertTyped<float>(raw, out, s, m, b);
    case DataType::Float64:
      return convertTyped<double>(raw, out, s, m, b);
    case DataType::Complex64:
      return convertComplex<float>(raw, out, s, m, b);
    case DataType::Complex128:
      return convertComplex<double>(raw, out, s, m, b);
    case DataType::Rgb24:
      return convertColour(raw, out, 3);
    case DataType::Rgba32:
      return convertColour(raw, out, 4);
  }
}

void convertChannelToFloat(const NiftiHeader& h, std::span<const std::uint8_t> raw, int channel,
                           float* out) {
  if (dataTypeInfo(h.datatype).kind != DataKind::Colour)
    throw Error("convertChannelToFloat: not a colour image");
  const std::size_t width = static_cast<std::size_t>(bytesPerVoxel(h.datatype));
  for (std::size_t i = 0; i < raw.size() / width; ++i) out[i] = raw[i * width + channel];
}

}  // namespace boldray::io
