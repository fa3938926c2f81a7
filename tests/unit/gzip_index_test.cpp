// Random access into gzip files (io/gzip_index.h): every read equals the same bytes of the file
// inflated whole, from any access point, across points and at the ends; a damaged or short file
// is a clear error; a file of several members (pigz) is refused so that it is read whole; and an
// on-demand run from a .nii.gz holds the index, not the voxels.

#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "boldray/io/file_bytes.h"
#include "boldray/io/gzip_index.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/util/error.h"
#include "boldray/volume/functional_series.h"
#include "support/test_support.h"

namespace boldray {
namespace {

/// 12 MB that compress a little (a smooth signal with noise), so blocks vary in size.
std::vector<std::uint8_t> sampleBytes() {
  std::vector<std::uint8_t> b(12'000'000);
  std::mt19937 random(7);
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = static_cast<std::uint8_t>((i / 977) % 200 + random() % 8);
  return b;
}

TEST(GzipIndex, EveryReadEqualsTheFileInflatedWhole) {
  const std::vector<std::uint8_t> data = sampleBytes();
  const std::string path = test::scratchDir("gzip_index") + "/sample.gz";
  test::writeBytes(path, io::gzipCompress(data, 6));
  std::int64_t streamed = 0;
  bool inOrder = true;
  const auto index = io::GzipIndex::build(
      path, std::int64_t(data.size()), std::int64_t{1} << 20, "data",
      [&](std::span<const std::uint8_t> piece) {
        inOrder = inOrder && std::equal(piece.begin(), piece.end(), data.begin() + streamed);
        streamed += std::int64_t(piece.size());
      });
  ASSERT_TRUE(index);
  EXPECT_TRUE(inOrder) << "the build pass hands out the inflated bytes in order";
  EXPECT_EQ(streamed, std::int64_t(data.size()));
  EXPECT_EQ(index->size(), std::int64_t(data.size()));
  EXPECT_GE(index->accessPoints(), 10u) << "about one point per MiB of output";
  std::mt19937_64 random(3);
  std::vector<std::pair<std::int64_t, std::size_t>> reads = {
      {0, 1}, {0, 100'000}, {std::int64_t(data.size()) - 5, 5}, {5'000'000, 3'000'000}};
  for (int i = 0; i < 40; ++i) {
    const auto offset = std::int64_t(random() % data.size());
    reads.push_back(
        {offset,
         std::size_t(random() % std::min<std::uint64_t>(2'500'000, data.size() - offset)) + 1});
  }
  for (const auto& [offset, n] : reads) {
    std::vector<std::uint8_t> out(n);
    index->read(offset, out);
    EXPECT_TRUE(std::equal(out.begin(), out.end(), data.begin() + offset))
        << "offset " << offset << ", " << n << " bytes";
  }
  // Consecutive pieces in one pass: each equals its bytes of the file, across access points,
  // from an offset between them, and up to the end.
  for (const auto& [from, size, pieces] :
       {std::tuple<std::int64_t, std::size_t, std::int64_t>{0, 1'000'000, 12},
        {1'234'567, 777'777, 9},
        {std::int64_t(data.size()) - 30, 10, 3},
        {42, 5, 1}}) {
    // Copies: clang 14 cannot capture structured bindings in a lambda (P1091, clang 16).
    const std::int64_t offset = from, count = pieces;
    const std::size_t piece = size;
    std::vector<std::uint8_t> out(piece);
    std::int64_t seen = 0;
    index->readPieces(offset, out, count, [&](std::int64_t k) {
      EXPECT_EQ(k, seen++);
      EXPECT_TRUE(
          std::equal(out.begin(), out.end(), data.begin() + offset + k * std::int64_t(piece)))
          << "piece " << k << " of " << count << " from " << offset;
    });
    EXPECT_EQ(seen, count) << "from " << offset;
  }
  std::vector<std::uint8_t> whole(2);
  EXPECT_THROW(index->readPieces(std::int64_t(data.size()) - 3, whole, 2, [](std::int64_t) {}),
               Error);  // the second piece would pass the end
  std::vector<std::uint8_t> past(10);
  EXPECT_THROW(index->read(std::int64_t(data.size()) - 5, past), Error);
}

TEST(GzipIndex, DamagedShortAndManyMemberFiles) {
  const std::vector<std::uint8_t> data = sampleBytes();
  const std::string dir = test::scratchDir("gzip_index_bad");
  std::vector<std::uint8_t> gz = io::gzipCompress(data, 6);
  // Damaged in the middle: the build pass names the file and the field.
  std::vector<std::uint8_t> damaged = gz;
  for (std::size_t i = damaged.size() / 2; i < damaged.size() / 2 + 64; ++i) damaged[i] ^= 0x5a;
  test::writeBytes(dir + "/damaged.gz", damaged);
  try {
    io::GzipIndex::build(dir + "/damaged.gz", std::int64_t(data.size()), 1 << 20, "data");
    ADD_FAILURE() << "a damaged stream was indexed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("damaged.gz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("data"), std::string::npos) << e.what();
  }
  // Short: the index covers what there is, which the reader compares with what it needs.
  test::writeBytes(dir + "/short.gz",
                   std::vector<std::uint8_t>(gz.begin(), gz.begin() + gz.size() / 3));
  const auto shortIndex =
      io::GzipIndex::build(dir + "/short.gz", std::int64_t(data.size()), 1 << 20, "data");
  ASSERT_TRUE(shortIndex);
  EXPECT_LT(shortIndex->size(), std::int64_t(data.size()));
  // Two members, as pigz writes: refused (read whole instead).
  std::vector<std::uint8_t> two = io::gzipCompress({data.data(), 1000}, 6);
  const std::vector<std::uint8_t> rest = io::gzipCompress({data.data() + 1000, 1000}, 6);
  two.insert(two.end(), rest.begin(), rest.end());
  test::writeBytes(dir + "/two.gz", two);
  EXPECT_FALSE(io::GzipIndex::build(dir + "/two.gz", 2000, 1 << 20, "data"));
}

TEST(GzipIndex, AnOnDemandRunHoldsTheIndexNotTheVoxels) {
  // 64×64×32 × 60 float32 (31 MB) as .nii.gz: on demand it is indexed, every time point reads
  // as the preloaded run's, and what is held is the index and the cache, a fraction of the run.
  io::NiftiWriteSpec spec;
  spec.dims = {64, 64, 32, 60};
  spec.datatype = io::DataType::Float32;
  std::vector<float> voxels(std::size_t(64 * 64 * 32 * 60));
  for (std::size_t i = 0; i < voxels.size(); ++i)
    voxels[i] = float(1000 + (i % 4099) * 0.25 + (i / (64 * 64 * 32)) * 3);
  const std::string path = test::scratchDir("gzip_index_run") + "/run.nii.gz";
  io::writeNifti(path, spec,
                 {reinterpret_cast<const std::uint8_t*>(voxels.data()), voxels.size() * 4});
  Warnings w;
  FunctionalSeries preload = FunctionalSeries::load(path, TimePointStorage::Preload, w);
  FunctionalSeries onDemand = FunctionalSeries::load(path, TimePointStorage::OnDemand, w);
  const std::int64_t perVolume = 64 * 64 * 32 * 4;
  onDemand.setCacheBytes(3 * perVolume);
  for (std::int64_t t : {59, 0, 31, 7, 31, 58, 1}) {
    EXPECT_EQ(onDemand.volumeAt(t).voxels, preload.convertedVolume(t).voxels) << t;
    EXPECT_FLOAT_EQ(onDemand.valueAt(t, 12345), preload.valueAt(t, 12345)) << t;
  }
  EXPECT_EQ(onDemand.timeCourse(777), preload.timeCourse(777));
  // The index (an access point about every time point: at most 61 of 32 KiB for 60 time points
  // of 512 KiB, 6 % of the run) and at most three converted time points.
  EXPECT_LE(onDemand.heldBytes(), 3 * perVolume + 61 * 33 * 1024);
  EXPECT_GE(onDemand.heldBytes(), 3 * perVolume);
  EXPECT_GE(preload.heldBytes(), 60 * perVolume);
}

}  // namespace
}  // namespace boldray
