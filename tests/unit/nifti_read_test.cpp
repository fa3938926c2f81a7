// NIfTI reading: every datatype, both byte orders, NIfTI-1 and -2, every container. Fixtures are
// written at test time; nibabel reads the same files as the oracle.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_writer.h"
#include "support/test_support.h"

namespace boldray {
namespace {

using io::DataType;

struct Case {
  DataType type;
  bool bigEndian;
  int version;
};

std::string caseName(const testing::TestParamInfo<Case>& info) {
  return std::string(io::dataTypeName(info.param.type)) + (info.param.bigEndian ? "_be" : "_le") +
         "_v" + std::to_string(info.param.version);
}

std::vector<double> sampleValues(DataType type, std::size_t n) {
  std::vector<double> v(n);
  const bool isSigned = type == DataType::Int8 || type == DataType::Int16 ||
                        type == DataType::Int32 || type == DataType::Float32 ||
                        type == DataType::Float64;
  const bool isFloat = type == DataType::Float32 || type == DataType::Float64;
  for (std::size_t i = 0; i < n; ++i) {
    double x = static_cast<double>((i * 37) % 100);
    if (isSigned) x -= 50;
    if (isFloat) x += 0.25;
    v[i] = x;
  }
  return v;
}

class NiftiRoundTrip : public testing::TestWithParam<Case> {};

TEST_P(NiftiRoundTrip, ReadsWhatWasWrittenAndAgreesWithNibabel) {
  const Case c = GetParam();
  const std::string dir = test::scratchDir("roundtrip_" + caseName({c, 0}));
  io::NiftiWriteSpec spec;
  spec.version = c.version;
  spec.bigEndian = c.bigEndian;
  spec.dims = {5, 4, 3, 2};
  spec.datatype = c.type;
  spec.worldFromVoxel.m = {{{-2, 0, 0, 40}, {0, 2.5, 0, -30}, {0, 0, 3, -10}, {0, 0, 0, 1}}};
  spec.repetitionTimeSeconds = 2.0;
  spec.sclSlope = 0.5;
  spec.sclInter = 10;
  const std::vector<double> stored = sampleValues(c.type, 5 * 4 * 3 * 2);
  const auto voxels = test::encodeVoxels(stored, c.type);
  const std::string path = dir + "/img.nii.gz";
  io::writeNifti(path, spec, voxels);

  const io::NiftiImage image = io::readNifti(path);
  const io::NiftiHeader& h = image.header();
  EXPECT_EQ(h.version, c.version);
  EXPECT_EQ(h.bigEndian, c.bigEndian);
  EXPECT_EQ(h.datatype, c.type);
  EXPECT_EQ(h.dim[0], 4);
  EXPECT_EQ(h.volumes, 2);
  EXPECT_DOUBLE_EQ(h.repetitionTimeSeconds(), 2.0);
  std::vector<float> values(stored.size());
  io::convertToFloat(h, image.bytes(), values.data());
  for (std::size_t i = 0; i < stored.size(); ++i)
    ASSERT_FLOAT_EQ(values[i], static_cast<float>(stored[i] * 0.5 + 10)) << i;

  const nlohmann::json oracle = test::nibabelOracle(path);
  EXPECT_EQ(oracle["datatype"], std::string(io::dataTypeName(c.type)));
  for (const auto& pick : oracle["values"])
    EXPECT_NEAR(values[pick[0].get<std::size_t>()], pick[1].get<double>(), 1e-6);
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (DataType t : {DataType::UInt8, DataType::Int8, DataType::Int16, DataType::UInt16,
                     DataType::Int32, DataType::UInt32, DataType::Float32, DataType::Float64})
    for (bool be : {false, true})
      for (int version : {1, 2}) cases.push_back({t, be, version});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllTypes, NiftiRoundTrip, testing::ValuesIn(allCases()), caseName);

io::NiftiWriteSpec smallSpec() {
  io::NiftiWriteSpec spec;
  spec.dims = {4, 3, 2};
  spec.datatype = DataType::Int16;
  return spec;
}

std::vector<std::uint8_t> smallVoxels() {
  std::vector<double> v(24);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<double>(i);
  return test::encodeVoxels(v, DataType::Int16);
}

void expectSmallImage(const std::string& path) {
  const io::NiftiImage image = io::readNifti(path);
  std::vector<float> values(24);
  io::convertToFloat(image.header(), image.bytes(), values.data());
  for (int i = 0; i < 24; ++i) ASSERT_EQ(values[i], static_cast<float>(i)) << path;
}

TEST(NiftiContainers, GzipIsDetectedByMagicNotName) {
  const std::string dir = test::scratchDir("containers_magic");
  const auto bytes = io::encodeNifti(smallSpec(), smallVoxels());
  test::writeBytes(dir + "/gzipped_but_named.nii", io::gzipCompress(bytes));
  test::writeBytes(dir + "/plain_but_named.nii.gz", bytes);
  EXPECT_TRUE(io::isGzipFile(dir + "/gzipped_but_named.nii"));
  EXPECT_FALSE(io::isGzipFile(dir + "/plain_but_named.nii.gz"));
  expectSmallImage(dir + "/gzipped_but_named.nii");
  expectSmallImage(dir + "/plain_but_named.nii.gz");
}

TEST(NiftiContainers, MultiMemberGzipAsPigzWritesIt) {
  const std::string dir = test::scratchDir("containers_multimember");
  const auto bytes = io::encodeNifti(smallSpec(), smallVoxels());
  const std::size_t half = bytes.size() / 2;
  auto first = io::gzipCompress(std::span(bytes).first(half));
  const auto second = io::gzipCompress(std::span(bytes).subspan(half));
  first.insert(first.end(), second.begin(), second.end());
  test::writeBytes(dir + "/multi.nii.gz", first);
  expectSmallImage(dir + "/multi.nii.gz");
}

TEST(NiftiContainers, HeaderImagePairFromEitherName) {
  const std::string dir = test::scratchDir("containers_pair");
  io::NiftiWriteSpec spec = smallSpec();
  spec.singleFile = false;
  test::writeBytes(dir + "/pair.hdr", io::encodeNifti(spec, {}));
  test::writeBytes(dir + "/pair.img", smallVoxels());
  expectSmallImage(dir + "/pair.hdr");
  expectSmallImage(dir + "/pair.img");
  EXPECT_FALSE(io::readNifti(dir + "/pair.hdr").header().singleFile);
}

TEST(NiftiScaling, ZeroOrNonFiniteSlopeMeansNoScaling) {
  const std::string dir = test::scratchDir("scaling");
  for (double slope : {0.0, std::nan(""), double(INFINITY)}) {
    io::NiftiWriteSpec spec = smallSpec();
    spec.sclSlope = slope;
    spec.sclInter = 100;
    io::writeNifti(dir + "/s.nii", spec, smallVoxels());
    const io::NiftiImage image = io::readNifti(dir + "/s.nii");
    EXPECT_FALSE(image.header().scalingApplies());
    EXPECT_EQ(image.info.warnings.empty(), slope == 0.0) << "slope " << slope;
    expectSmallImage(dir + "/s.nii");
  }
}

TEST(NiftiUnits, SpatialAndTimeUnitsAreConverted) {
  const std::string dir = test::scratchDir("units");
  io::NiftiWriteSpec spec = smallSpec();
  spec.dims = {4, 3, 2, 3};
  spec.repetitionTimeSeconds = 2500;  // stored in ms
  spec.xyztUnits = 2 | 16;            // mm, ms
  std::vector<double> v(72, 1.0);
  io::writeNifti(dir + "/ms.nii", spec, test::encodeVoxels(v, DataType::Int16));
  EXPECT_DOUBLE_EQ(io::readNiftiInfo(dir + "/ms.nii").header.repetitionTimeSeconds(), 2.5);
  spec.xyztUnits = 1 | 8;  // metres
  io::writeNifti(dir + "/m.nii", spec, test::encodeVoxels(v, DataType::Int16));
  EXPECT_DOUBLE_EQ(io::readNiftiInfo(dir + "/m.nii").header.mmPerSpatialUnit(), 1000.0);
}

TEST(NiftiTypes, ComplexReadsAsMagnitudeInBothByteOrders) {
  const std::string dir = test::scratchDir("complex");
  for (bool bigEndian : {false, true})
    for (DataType type : {DataType::Complex64, DataType::Complex128}) {
      io::NiftiWriteSpec spec;
      spec.dims = {2, 1, 1};
      spec.datatype = type;
      spec.bigEndian = bigEndian;
      std::vector<std::uint8_t> voxels;
      auto put = [&](auto re, auto im) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(&re);
        voxels.insert(voxels.end(), p, p + sizeof re);
        p = reinterpret_cast<const std::uint8_t*>(&im);
        voxels.insert(voxels.end(), p, p + sizeof im);
      };
      if (type == DataType::Complex64)
        put(3.0f, 4.0f), put(-5.0f, 12.0f);
      else
        put(3.0, 4.0), put(-5.0, 12.0);
      // encodeNifti swaps whole voxels; complex needs per-component swaps, so write LE/BE by hand.
      std::vector<std::uint8_t> bytes = io::encodeNifti(spec, {});
      bytes.resize(352);
      if (bigEndian) {
        const int w = io::bytesPerComponent(type);
        for (std::size_t i = 0; i < voxels.size(); i += w)
          std::reverse(voxels.begin() + i, voxels.begin() + i + w);
      }
      bytes.insert(bytes.end(), voxels.begin(), voxels.end());
      const std::string path = dir + "/c.nii";
      test::writeBytes(path, bytes);
      const io::NiftiImage image = io::readNifti(path);
      std::vector<float> v(2);
      io::convertToFloat(image.header(), image.bytes(), v.data());
      EXPECT_FLOAT_EQ(v[0], 5.0f) << io::dataTypeName(type) << bigEndian;
      EXPECT_FLOAT_EQ(v[1], 13.0f);
      EXPECT_NE(image.info.warnings.at(0).find("magnitude"), std::string::npos);
    }
}

TEST(NiftiTypes, SixtyFourBitIntegersAndRgb) {
  const std::string dir = test::scratchDir("int64");
  io::NiftiWriteSpec spec;
  spec.dims = {3, 1, 1};
  spec.datatype = DataType::Int64;
  spec.bigEndian = true;
  const std::int64_t ints[3] = {-7, 0, 1234567};
  io::writeNifti(dir + "/i.nii", spec, std::span(reinterpret_cast<const std::uint8_t*>(ints), 24));
  const io::NiftiImage image = io::readNifti(dir + "/i.nii");
  std::vector<float> v(3);
  io::convertToFloat(image.header(), image.bytes(), v.data());
  EXPECT_EQ(v[0], -7.0f);
  EXPECT_EQ(v[2], 1234567.0f);
  const auto oracle = test::nibabelOracle(dir + "/i.nii");
  EXPECT_EQ(oracle["datatype"], "int64");

  spec.datatype = DataType::Rgb24;
  const std::uint8_t rgb[9] = {255, 0, 0, 0, 255, 0, 10, 20, 30};
  io::writeNifti(dir + "/rgb.nii", spec, rgb);
  const io::NiftiImage colour = io::readNifti(dir + "/rgb.nii");
  io::convertToFloat(colour.header(), colour.bytes(), v.data());
  EXPECT_NEAR(v[0], 0.299 * 255, 1e-3);
  EXPECT_NEAR(v[1], 0.587 * 255, 1e-3);
  EXPECT_NEAR(v[2], 0.299 * 10 + 0.587 * 20 + 0.114 * 30, 1e-3);
  EXPECT_NE(colour.info.warnings.at(0).find("luminance"), std::string::npos);
}

TEST(NiftiContainers, GzippedImageOfAPair) {
  const std::string dir = test::scratchDir("pair_gz");
  io::NiftiWriteSpec spec = smallSpec();
  spec.singleFile = false;
  test::writeBytes(dir + "/p.hdr", io::encodeNifti(spec, {}));
  test::writeBytes(dir + "/p.img.gz", io::gzipCompress(smallVoxels()));
  expectSmallImage(dir + "/p.hdr");
}

}  // namespace
}  // namespace boldray

namespace boldray {
namespace {

/// Anonymous resident memory of this process (not the file pages a mapping brings in), bytes.
std::int64_t anonymousResidentBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("RssAnon:", 0) == 0) return std::stoll(line.substr(8)) * 1024;
  return -1;
}

TEST(NiftiMapping, AnUncompressedRunIsMappedNotReadAndReadsAsTheCopyDoes) {
  // 64×64×32 × 160 int16 (42 MB), in this machine's byte order, as one .nii and as a pair.
  const std::string dir = test::scratchDir("mapped");
  io::NiftiWriteSpec spec;
  spec.dims = {64, 64, 32, 160};
  const std::size_t n = 64 * 64 * 32 * 160;
  std::vector<std::uint8_t> bytes(n * 2);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::int16_t>((i * 2654435761u) % 4001);
    std::memcpy(bytes.data() + 2 * i, &v, 2);
  }
  io::writeNifti(dir + "/run.nii", spec, bytes);
  spec.singleFile = false;
  test::writeBytes(dir + "/pair.hdr", io::encodeNifti(spec, {}));
  test::writeBytes(dir + "/pair.img", bytes);
  bytes = {};
  for (const std::string name : {"/run.nii", "/pair.hdr"}) {
    const std::int64_t before = anonymousResidentBytes();
    const io::NiftiImage mapped = io::readNifti(dir + name);
    EXPECT_FALSE(mapped.held) << name << ": read, not mapped";
    // Converting two time points touches their pages only; nothing of the run was copied.
    std::vector<float> a(64 * 64 * 32), b(a.size());
    io::convertToFloat(mapped.header(), mapped.volumeBytes(7), a.data());
    io::convertToFloat(mapped.header(), mapped.volumeBytes(150), a.data());
    EXPECT_LT(anonymousResidentBytes() - before, 8 << 20) << name;
    io::ReadOptions read;
    read.mapUncompressed = false;
    const io::NiftiImage copied = io::readNifti(dir + name, read);
    EXPECT_TRUE(copied.held);
    for (std::int64_t t : {0, 7, 159}) {
      io::convertToFloat(mapped.header(), mapped.volumeBytes(t), a.data());
      io::convertToFloat(copied.header(), copied.volumeBytes(t), b.data());
      EXPECT_EQ(a, b) << name << " time " << t;
    }
  }
}

}  // namespace
}  // namespace boldray
