#include "boldray/io/nifti_writer.h"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <memory>

#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_transform.h"
#include "boldray/util/bit_cast.h"
#include "boldray/util/error.h"

namespace boldray::io {
namespace {

class FieldWriter {
 public:
  FieldWriter(std::vector<std::uint8_t>& bytes, bool swap) : bytes_(bytes), swap_(swap) {}
  template <typename T>
  void put(std::size_t offset, T value) {
    auto raw = bitCast<std::array<std::uint8_t, sizeof(T)>>(value);
    if (swap_) std::reverse(raw.begin(), raw.end());
    std::memcpy(bytes_.data() + offset, raw.data(), sizeof(T));
  }
  void text(std::size_t offset, std::string_view s, std::size_t capacity) {
    std::memcpy(bytes_.data() + offset, s.data(), std::min(s.size(), capacity - 1));
  }

 private:
  std::vector<std::uint8_t>& bytes_;
  bool swap_;
};

}  // namespace

std::vector<std::uint8_t> encodeNifti(const NiftiWriteSpec& spec,
                                      std::span<const std::uint8_t> voxels) {
  if (spec.dims.empty() || spec.dims.size() > 7) throw Error("encodeNifti: 1 to 7 dims required");
  const bool v1 = spec.version == 1;
  const std::size_t headerSize = v1 ? 348 : 540;
  const std::size_t offset = headerSize + 4;  // + extension flag bytes (all zero)
  std::vector<std::uint8_t> out(spec.singleFile ? offset : offset, 0);
  const bool swap = spec.bigEndian != (std::endian::native == std::endian::big);
  FieldWriter w(out, swap);
  const QformParams q = qformFromWorldFromVoxel(spec.worldFromVoxel);
  std::array<double, 8> pixdim{
      q.qfac, q.spacing[0], q.spacing[1], q.spacing[2], spec.repetitionTimeSeconds, 0, 0, 0};
  const int bitpix = 8 * bytesPerVoxel(spec.datatype);
  const double voxOffset = spec.singleFile ? static_cast<double>(offset) : 0.0;
  const auto ndim = static_cast<std::int64_t>(spec.dims.size());
  if (v1) {
    w.put<std::int32_t>(0, 348);
    w.put<std::int16_t>(40, static_cast<std::int16_t>(ndim));
    for (std::size_t i = 0; i < 7; ++i)
      w.put<std::int16_t>(42 + 2 * i,
                          static_cast<std::int16_t>(i < spec.dims.size() ? spec.dims[i] : 1));
    w.put<std::int16_t>(70, static_cast<std::int16_t>(spec.datatype));
    w.put<std::int16_t>(72, static_cast<std::int16_t>(bitpix));
    for (int i = 0; i < 8; ++i) w.put<float>(76 + 4 * i, static_cast<float>(pixdim[i]));
    w.put<float>(108, static_cast<float>(voxOffset));
    w.put<float>(112, static_cast<float>(spec.sclSlope));
    w.put<float>(116, static_cast<float>(spec.sclInter));
    w.put<std::uint8_t>(123, static_cast<std::uint8_t>(spec.xyztUnits));
    w.put<float>(124, static_cast<float>(spec.calMax));
    w.put<float>(128, static_cast<float>(spec.calMin));
    w.text(148, spec.description, 80);
    w.put<std::int16_t>(252, static_cast<std::int16_t>(spec.qformCode));
    w.put<std::int16_t>(254, static_cast<std::int16_t>(spec.sformCode));
    for (int i = 0; i < 3; ++i) w.put<float>(256 + 4 * i, static_cast<float>(q.quatern[i]));
    for (int i = 0; i < 3; ++i) w.put<float>(268 + 4 * i, static_cast<float>(q.qoffset[i]));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        w.put<float>(280 + 16 * r + 4 * c, static_cast<float>(spec.worldFromVoxel.m[r][c]));
    w.text(344, spec.singleFile ? "n+1" : "ni1", 4);
  } else {
    w.put<std::int32_t>(0, 540);
    w.text(4, spec.singleFile ? "n+2" : "ni2", 4);
    static constexpr std::uint8_t kTail[4] = {'\r', '\n', 0x1a, '\n'};
    std::memcpy(out.data() + 8, kTail, 4);
    w.put<std::int16_t>(12, static_cast<std::int16_t>(spec.datatype));
    w.put<std::int16_t>(14, static_cast<std::int16_t>(bitpix));
    w.put<std::int64_t>(16, ndim);
    for (std::size_t i = 0; i < 7; ++i)
      w.put<std::int64_t>(24 + 8 * i, i < spec.dims.size() ? spec.dims[i] : 1);
    for (int i = 0; i < 8; ++i) w.put<double>(104 + 8 * i, pixdim[i]);
    w.put<std::int64_t>(168, static_cast<std::int64_t>(voxOffset));
    w.put<double>(176, spec.sclSlope);
    w.put<double>(184, spec.sclInter);
    w.put<double>(192, spec.calMax);
    w.put<double>(200, spec.calMin);
    w.text(240, spec.description, 80);
    w.put<std::int32_t>(344, spec.qformCode);
    w.put<std::int32_t>(348, spec.sformCode);
    for (int i = 0; i < 3; ++i) w.put<double>(352 + 8 * i, q.quatern[i]);
    for (int i = 0; i < 3; ++i) w.put<double>(376 + 8 * i, q.qoffset[i]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) w.put<double>(400 + 32 * r + 8 * c, spec.worldFromVoxel.m[r][c]);
    w.put<std::int32_t>(500, spec.xyztUnits);
  }
  if (!spec.singleFile) return out;
  const std::size_t width = static_cast<std::size_t>(bytesPerComponent(spec.datatype));
  out.insert(out.end(), voxels.begin(), voxels.end());
  if (swap && width > 1)
    for (std::size_t i = offset; i + width <= out.size(); i += width)
      std::reverse(out.begin() + i, out.begin() + i + width);
  return out;
}

// libdeflate, not zlib: one call over the whole buffer (which a writer has anyway), 3-4x faster
// at the same level and ratio.
std::vector<std::uint8_t> gzipCompress(std::span<const std::uint8_t> bytes, int level) {
  struct Freer {
    void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
  };
  const std::unique_ptr<libdeflate_compressor, Freer> c(libdeflate_alloc_compressor(level));
  if (!c) throw Error("libdeflate: cannot make a compressor of level " + std::to_string(level));
  std::vector<std::uint8_t> out(libdeflate_gzip_compress_bound(c.get(), bytes.size()));
  const std::size_t size =
      libdeflate_gzip_compress(c.get(), bytes.data(), bytes.size(), out.data(), out.size());
  if (size == 0) throw Error("libdeflate: gzip compression failed");
  out.resize(size);
  return out;
}

void writeNifti(const std::string& path, const NiftiWriteSpec& spec,
                std::span<const std::uint8_t> voxels) {
  std::vector<std::uint8_t> bytes = encodeNifti(spec, voxels);
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  if (gz) bytes = gzipCompress(bytes, 3);
  writeFileAtomically(path, bytes);
}

NiftiStreamWriter::NiftiStreamWriter(std::string path, const NiftiWriteSpec& spec, int gzipLevel)
    : path_(std::move(path)), tmp_(partialPath(path_)) {
  if (spec.bigEndian != (std::endian::native == std::endian::big) || !spec.singleFile)
    throw Error("NiftiStreamWriter: host byte order, single file only");
  std::vector<std::uint8_t> header = encodeNifti(spec, {});
  std::int64_t voxels = 1;
  for (std::int64_t d : spec.dims) voxels *= d;
  remaining_ = voxels * bytesPerVoxel(spec.datatype);
  const bool gz = path_.size() > 3 && path_.compare(path_.size() - 3, 3, ".gz") == 0;
  if (gz) {
    const std::string mode = "wb" + std::to_string(std::clamp(gzipLevel, 1, 9));
    gz_ = gzopen(tmp_.c_str(), mode.c_str());
    if (gz_) gzbuffer(static_cast<gzFile>(gz_), 1 << 20);
  } else {
    plain_ = std::fopen(tmp_.c_str(), "wb");
  }
  if (!gz_ && !plain_) throwFileError(path_, "", "cannot open for writing");
  // The header is written whole: a single file's voxels start right after it (vox_offset).
  const std::int64_t keep = remaining_;
  remaining_ = static_cast<std::int64_t>(header.size());
  write(header);
  remaining_ = keep;
}

NiftiStreamWriter::~NiftiStreamWriter() {
  if (gz_) gzclose(static_cast<gzFile>(gz_));
  if (plain_) std::fclose(plain_);
  if (gz_ || plain_) std::remove(tmp_.c_str());
}

void NiftiStreamWriter::write(std::span<const std::uint8_t> bytes) {
  if (static_cast<std::int64_t>(bytes.size()) > remaining_)
    throwFileError(path_, "data", "more voxels given than the header declares");
  remaining_ -= static_cast<std::int64_t>(bytes.size());
  constexpr std::size_t kPiece = std::size_t{1} << 30;  // gzwrite takes an unsigned count
  for (std::size_t done = 0; done < bytes.size(); done += kPiece) {
    const std::size_t n = std::min(kPiece, bytes.size() - done);
    const bool ok = gz_ ? gzwrite(static_cast<gzFile>(gz_), bytes.data() + done,
                                  static_cast<unsigned>(n)) == static_cast<int>(n)
                        : std::fwrite(bytes.data() + done, 1, n, plain_) == n;
    if (!ok) throwFileError(path_, "", "write failed (disk full?)");
  }
}

void NiftiStreamWriter::append(std::span<const std::uint8_t> voxels) {
  write(voxels);
}

void NiftiStreamWriter::commit() {
  if (remaining_ != 0)
    throwFileError(path_, "data", std::to_string(remaining_) + " declared bytes were not given");
  const bool closed = gz_ ? gzclose(static_cast<gzFile>(gz_)) == Z_OK : std::fclose(plain_) == 0;
  gz_ = nullptr;
  plain_ = nullptr;
  if (!closed) {
    std::remove(tmp_.c_str());
    throwFileError(path_, "", "write failed (disk full?)");
  }
  renameIntoPlace(tmp_, path_);
}

}  // namespace boldray::io
