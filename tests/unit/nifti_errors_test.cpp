// Bad input gets one clear error naming the file and the field — never a crash or a huge
// allocation. Each case patches a valid header written at test time.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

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
  // gzip: the uncompressed size is unknown until read, so the cap must stop it first.
  expectError(io::gzipCompress(b), "dim", "memory cap", "cap.nii.gz");
  // Uncompressed: the file is visibly too short for what it declares.
  expectError(b, "data", "truncated");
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
  for (std::int16_t code : {0, 1, 1536, 2048, 999, -4}) {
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

TEST(NiftiErrors, FiveDimensionsAreRefusedClearly) {
  Bytes b = validFile();
  patch<std::int16_t>(b, 40, 5);
  patch<std::int16_t>(b, 48, 1);  // dim[4]
  patch<std::int16_t>(b, 50, 3);  // dim[5]
  expectError(b, "dim[5]", "more than 4 dimensions");
}

TEST(NiftiErrors, CiftiIsNotAVolume) {
  Bytes b = validFile(2);
  patch<std::int32_t>(b, 504, 3001);  // intent: dense connectivity
  expectError(b, "intent_code", "CIFTI");
  // The real CIFTI-2 file nibabel ships.
  try {
    io::readNifti(test::nibabelDataDir() + "/row_major.dconn.nii");
    ADD_FAILURE() << "CIFTI file accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CIFTI"), std::string::npos) << e.what();
  }
}

/// A single-file image with one extension of `code` and `size` bytes before the data.
Bytes withExtension(std::int32_t code, std::int32_t size) {
  io::NiftiWriteSpec spec;
  spec.dims = {4, 3, 2};
  const Bytes voxels = test::encodeVoxels(std::vector<double>(24, 7.0), io::DataType::Int16);
  Bytes b = io::encodeNifti(spec, voxels);
  Bytes ext(48, 0);
  std::memcpy(ext.data(), &size, 4);
  std::memcpy(ext.data() + 4, &code, 4);
  std::memcpy(ext.data() + 8, "a comment", 9);
  b.insert(b.begin() + 352, ext.begin(), ext.end());
  b[348] = 1;  // extender: extensions follow
  patch<float>(b, 108, 352.0f + 48);
  return b;
}

TEST(NiftiExtensions, AreSkippedSafely) {
  const std::string dir = test::scratchDir("ext");
  test::writeBytes(dir + "/comment.nii", withExtension(6, 48));
  const io::NiftiImage ok = io::readNifti(dir + "/comment.nii");
  EXPECT_TRUE(ok.info.warnings.empty());
  std::vector<float> v(24);
  io::convertToFloat(ok.header(), ok.bytes(), v.data());
  EXPECT_EQ(v[23], 7.0f);

  test::writeBytes(dir + "/badsize.nii", withExtension(6, 1000));
  const io::NiftiImage bad = io::readNifti(dir + "/badsize.nii");
  ASSERT_EQ(bad.info.warnings.size(), 1u);
  EXPECT_NE(bad.info.warnings[0].find("extension"), std::string::npos);
  io::convertToFloat(bad.header(), bad.bytes(), v.data());
  EXPECT_EQ(v[0], 7.0f);

  expectError(withExtension(32, 48), "extension", "CIFTI");
}

TEST(NiftiErrors, PairMagicInsideASingleNii) {
  Bytes b = validFile();
  std::memcpy(b.data() + 344, "ni1", 4);
  expectError(b, "magic", "single .nii file");
}

TEST(NiftiWarnings, InfiniteInterceptMeansNoScaling) {
  Bytes b = validFile();
  patch<float>(b, 112, 2.0f);
  patch<float>(b, 116, INFINITY);
  const std::string path = test::scratchDir("inter") + "/i.nii";
  test::writeBytes(path, b);
  const io::NiftiImage image = io::readNifti(path);
  EXPECT_FALSE(image.header().scalingApplies());
  ASSERT_EQ(image.info.warnings.size(), 1u);
  EXPECT_NE(image.info.warnings[0].find("scl_inter"), std::string::npos);
  std::vector<float> v(24);
  io::convertToFloat(image.header(), image.bytes(), v.data());
  EXPECT_EQ(v[5], 7.0f);
}

TEST(NiftiWarnings, UnknownUnitsWarnAndNonTimeAxesHaveNoTr) {
  const std::string dir = test::scratchDir("units");
  Bytes b = validFile();
  b[123] = 5 | 8;  // unknown spatial code
  test::writeBytes(dir + "/space.nii", b);
  EXPECT_NE(io::readNifti(dir + "/space.nii").info.warnings.at(0).find("spatial unit"),
            std::string::npos);
  b[123] = 2 | 32;  // Hz
  patch<float>(b, 92, 2.0f);
  test::writeBytes(dir + "/hz.nii", b);
  const io::NiftiImage hz = io::readNifti(dir + "/hz.nii");
  EXPECT_EQ(hz.header().repetitionTimeSeconds(), 0.0);
  EXPECT_NE(hz.info.warnings.at(0).find("not time"), std::string::npos);
}

TEST(NiftiErrors, GzipWithBadCrcIsRejected) {
  Bytes gz = io::gzipCompress(validFile());
  gz[gz.size() - 6] ^= 0xff;  // inside the CRC-32 trailer
  expectError(gz, "data", "corrupt", "crc.nii.gz");
}

TEST(NiftiErrors, GzipBombStopsAtTheDeclaredSize) {
  // 2×2×2 int16 declared, then 64 MiB of zeros, with the compressed stream damaged far past the
  // declared size. A reader that stops at the declared size (plus its 1 MiB read-ahead for the
  // CRC) never meets the damage; one that inflated the whole bomb would (at the latest at the
  // CRC) and throw. No timing involved.
  io::NiftiWriteSpec spec;
  spec.dims = {2, 2, 2};
  Bytes b = io::encodeNifti(spec, test::encodeVoxels(std::vector<double>(8, 3.0), spec.datatype));
  b.resize(b.size() + (std::size_t{64} << 20), 0);
  Bytes gz = io::gzipCompress(b, 1);
  gz[gz.size() * 3 / 4] ^= 0x55;
  const std::string dir = test::scratchDir("bomb");
  test::writeBytes(dir + "/bomb.nii.gz", gz);
  const io::NiftiImage image = io::readNifti(dir + "/bomb.nii.gz");
  EXPECT_EQ(image.bytes().size(), 16u);
  std::vector<float> v(8);
  io::convertToFloat(image.header(), image.bytes(), v.data());
  EXPECT_EQ(v[7], 3.0f);
  // The control: the same damage within what must be read is reported.
  Bytes small = io::gzipCompress(
      io::encodeNifti(spec, test::encodeVoxels(std::vector<double>(8, 3.0), spec.datatype)));
  small[small.size() - 6] ^= 0xff;
  test::writeBytes(dir + "/damaged.nii.gz", small);
  EXPECT_THROW(io::readNifti(dir + "/damaged.nii.gz"), Error);
}

TEST(NiftiErrors, AVoxOffsetPastTheDataIsRefusedByNameWithoutAllocatingIt) {
  // The fuzzer's finding (tests/fuzz/corpus/nifti): 79 bytes of .nii.gz whose header says
  // vox_offset = 3.78e11. It used to end in a bare "out of memory".
  const std::string finding = test::testSourceDir() + "/fuzz/corpus/nifti/vox-offset-3.8e11.nii.gz";
  try {
    io::readNifti(finding);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(finding + ": vox_offset: "), std::string::npos) << m;
    EXPECT_NE(m.find("past the end of the data"), std::string::npos) << m;
  }
  // A declared size no gzip stream of this length can hold is refused by name too.
  Bytes big = validFile();
  patch<std::int16_t>(big, 42, 30000);  // 30000×3×2 int16: 360 kB from a ~100-byte stream
  expectError(io::gzipCompress(big), "data", "inflate to at most", "big.nii.gz");
  // A large offset that is true (2 MiB of padding in the gzip stream) is streamed past.
  Bytes b = validFile();
  const std::size_t offset = (std::size_t{2} << 20) + 352;
  Bytes padded(b.begin(), b.begin() + 352);
  padded.resize(offset, 0);
  padded.insert(padded.end(), b.begin() + 352, b.end());
  patch<float>(padded, 108, static_cast<float>(offset));
  const std::string path = test::scratchDir("errors_offset") + "/far.nii.gz";
  test::writeBytes(path, io::gzipCompress(padded));
  const io::NiftiImage image = io::readNifti(path);
  ASSERT_EQ(image.bytes().size(), 48u);
  std::vector<float> v(24);
  io::convertToFloat(image.header(), image.bytes(), v.data());
  EXPECT_EQ(v[23], 7.0f);
  // Cut short inside the padding: the offset is what the file cannot reach.
  Bytes cut(padded.begin(), padded.begin() + (std::int64_t{1} << 20));
  expectError(io::gzipCompress(cut), "vox_offset", "past the end", "cut_offset.nii.gz");
}

TEST(NiftiErrors, TheRegressionCorpusGivesClearErrorsNeverACrash) {
  // Minimized inputs the fuzzers found, kept in the repository: each must load or give a
  // boldray::Error naming its file — never another exception (a bad_alloc included).
  const std::filesystem::path corpus =
      std::filesystem::path(test::testSourceDir()) / "fuzz" / "corpus" / "nifti";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    ++files;
    const std::string path = entry.path().string();
    try {
      io::ReadOptions options;
      options.maxDataBytes = std::int64_t{256} << 20;
      io::readNifti(path, options);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
  EXPECT_GE(files, 1);
}

}  // namespace
}  // namespace boldray
