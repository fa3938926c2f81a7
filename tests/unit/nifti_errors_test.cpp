// Bad input gets one clear error naming the file and the field — never a crash or a huge
// allocation. Each case patches a valid header written at test time.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "boldray/io/nifti_reader.h"
#include "support/test_support.h"

namespace boldray {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes validFile(int version = 1) {
  io::NiftiWriteSpec spec;
  spec.version = version;
  spec.dims = {4, 3, 2};
  spec.datatype = io::DataType::Int16;
  return io::encodeNifti(spec, test::encodeVoxels(std::vector<double>(24, 7.0), spec.datatype));
}

template <typename T>
void patch(Bytes& bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

/// Expects reading `bytes` (as FILE) to fail with a message that names the file and `field`.
void expectError(const Bytes& bytes, const std::string& field, const std::string& detail,
                 const std::string& fileName = "bad.nii") {
  const std::string path = test::scratchDir("errors") + "/" + fileName;
  test::writeBytes(path, bytes);
  try {
    io::readNifti(path);
    ADD_FAILURE() << "no error for field " << field;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(field), std::string::npos) << message;
    EXPECT_NE(message.find(detail), std::string::npos) << message;
  }
}

TEST(NiftiErrors, TruncatedHeader) {
  Bytes b = validFile();
  b.resize(200);
  expectError(b, "header", "truncated");
  Bytes v2 = validFile(2);
  v2.resize(400);
  expectError(v2, "header", "NIfTI-2 header needs 540");
  expectError({}, "header", "truncated");
}

TEST(NiftiErrors, SizeofHdrWrongInBothByteOrders) {
  Bytes b = validFile();
  patch<std::int32_t>(b, 0, 349);
  expectError(b, "sizeof_hdr", "not a NIfTI file");
}

TEST(NiftiErrors, DimZeroOutOfRange) {
  for (std::int16_t d0 : {0, 8, -1}) {
    Bytes b = validFile();
    patch<std::int16_t>(b, 40, d0);
    expectError(b, "dim[0]", "outside 1..7");
  }
  for (std::int64_t d0 : {200, -5}) {  // libnifti 3.0.1 writes out of bounds on 200 (#195)
    Bytes b = validFile(2);
    patch<std::int64_t>(b, 16, d0);
    expectError(b, "dim[0]", "outside 1..7");
  }
}

TEST(NiftiErrors, NonPositiveDimension) {
  Bytes b = validFile();
  patch<std::int16_t>(b, 44, 0);
  expectError(b, "dim[2]", "at least 1");
  patch<std::int16_t>(b, 44, -3);
  expectError(b, "dim[2]", "at least 1");
}

TEST(NiftiErrors, DimensionProductOverflows) {
  Bytes b = validFile(2);
  patch<std::int64_t>(b, 24, std::int64_t{1} << 40);
  patch<std::int64_t>(b, 32, std::int64_t{1} << 30);
  expectError(b, "dim", "overflows");
}

TEST(NiftiErrors, DeclaredSizeBeyondMemoryCapIsRefusedBeforeAllocating) {
  Bytes b = validFile(2);
  for (int i = 0; i < 3; ++i) patch<std::int64_t>(b, 24 + 8 * i, 4000);  // 128 GB of int16
  expectError(b, "dim", "memory cap");
}

TEST(NiftiErrors, DeclaredSizeBeyondTheFile) {
  Bytes b = validFile();
  b.resize(b.size() - 10);
  expectError(b, "data", "truncated");
  expectError(io::gzipCompress(b), "data", "truncated", "bad.nii.gz");
}

TEST(NiftiErrors, TruncatedAndCorruptGzip) {
  Bytes gz = io::gzipCompress(validFile());
  Bytes cut(gz.begin(), gz.begin() + static_cast<long>(gz.size() / 2));
  expectError(cut, "", "truncated", "cut.nii.gz");
  Bytes corrupt = gz;
  for (std::size_t i = 12; i < corrupt.size() - 8; i += 3) corrupt[i] ^= 0x5a;
  const std::string path = test::scratchDir("errors_gz") + "/corrupt.nii.gz";
  test::writeBytes(path, corrupt);
  EXPECT_THROW(io::readNifti(path), Error);
}

TEST(NiftiErrors, VoxOffsetNotUsable) {
  for (float off : {std::nanf(""), -16.0f, 352.5f, 100.0f, INFINITY}) {
    Bytes b = validFile();
    patch<float>(b, 108, off);
    expectError(b, "vox_offset", "");
  }
  Bytes b = validFile();
  patch<float>(b, 108, 1.0e6f);  // beyond the end of the file
  expectError(b, "data", "truncated");
}

TEST(NiftiErrors, BadMagic) {
  Bytes b = validFile();
  std::memcpy(b.data() + 344, "xyz", 4);
  expectError(b, "magic", "not 'n+1' or 'ni1'");
  Bytes v2 = validFile(2);
  v2[9] = 'X';
  expectError(v2, "magic", "NIfTI-2");
}

TEST(NiftiErrors, UnsupportedDatatype) {
  for (std::int16_t code : {128, 32, 1792, 0, 2304, 999}) {
    Bytes b = validFile();
    patch<std::int16_t>(b, 70, code);
    expectError(b, "datatype", "not supported");
  }
}

TEST(NiftiErrors, MissingFilesAndFolders) {
  const std::string dir = test::scratchDir("errors_missing");
  EXPECT_THROW(io::readNifti(dir + "/nothing.nii"), Error);
  EXPECT_THROW(io::readNifti(dir), Error);
  io::NiftiWriteSpec spec;
  spec.dims = {2, 2, 2};
  spec.singleFile = false;
  test::writeBytes(dir + "/lonely.hdr", io::encodeNifti(spec, {}));
  try {
    io::readNifti(dir + "/lonely.hdr");
    ADD_FAILURE() << "a header without its image must fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lonely.img"), std::string::npos) << e.what();
  }
}

TEST(NiftiWarnings, RepairableFieldsWarn) {
  Bytes b = validFile();
  patch<std::int16_t>(b, 72, 8);       // bitpix does not match int16
  patch<float>(b, 80, -2.0f);          // pixdim[1] negative
  patch<float>(b, 84, std::nanf(""));  // pixdim[2] NaN
  patch<std::int16_t>(b, 252, 9);      // qform_code out of range
  const std::string path = test::scratchDir("warnings") + "/w.nii";
  test::writeBytes(path, b);
  const io::NiftiImage image = io::readNifti(path);
  std::string all;
  for (const auto& w : image.info.warnings) all += w + "\n";
  EXPECT_NE(all.find("bitpix"), std::string::npos) << all;
  EXPECT_NE(all.find("pixdim[1]"), std::string::npos) << all;
  EXPECT_NE(all.find("pixdim[2]"), std::string::npos) << all;
  EXPECT_NE(all.find("qform_code"), std::string::npos) << all;
  EXPECT_EQ(image.header().pixdim[1], 2.0);
  EXPECT_EQ(image.header().pixdim[2], 1.0);
  EXPECT_EQ(image.header().qformCode, 0);
}

}  // namespace
}  // namespace boldray
