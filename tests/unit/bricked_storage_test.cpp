// A volume held only as bricks (the loaded anatomy) reads, sums and bounds exactly as the float
// volume it stands for, and bricks made straight from a file's voxels equal those made from
// their float conversion.

#include <gtest/gtest.h>

#include "boldray/io/nifti_writer.h"
#include "boldray/volume/bricked_volume.h"
#include "boldray/volume/macrocell_grid.h"
#include "boldray/volume/statistics.h"
#include "support/test_support.h"

namespace boldray {
namespace {

Volume heldAsBricks(const Volume& v) {
  Volume b;
  b.grid = v.grid;
  b.bricked = std::make_shared<const BrickedVolume>(makeBricked(v));
  return b;
}

void expectSameBricks(const BrickedVolume& a, const BrickedVolume& b) {
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.bricks, b.bricks);
  EXPECT_EQ(a.compact, b.compact);
  EXPECT_EQ(a.compactOffset, b.compactOffset);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i)  // NaN equals NaN here
    ASSERT_TRUE(a.values[i] == b.values[i] || (std::isnan(a.values[i]) && std::isnan(b.values[i])))
        << i;
}

TEST(BrickedStorage, ReadsSumsAndBoundsAsTheFloatVolume) {
  // Dims that are not multiples of the brick (8) and zeros, which percentiles leave out.
  const Grid grid = Grid::make({19, 10, 9}, Mat4::identity());
  const Volume signed16 = test::makeVolume(grid, [](double i, double j, double k) {
    return (int(i + j) % 5 == 0) ? 0.0 : i * 97 - j * 3001 + k;
  });
  Volume unsigned16 = signed16, fraction = signed16;
  for (float& v : unsigned16.voxels) v = std::abs(v) * 2;  // 0 … ~60000: int16 with an offset
  fraction.voxels[5] += 0.5f;                              // float bricks
  const double fractions[4] = {0.0, 0.02, 0.5, 0.995};
  for (const Volume* v : std::initializer_list<const Volume*>{&signed16, &unsigned16, &fraction}) {
    const Volume b = heldAsBricks(*v);
    ASSERT_TRUE(b.isBricked());
    EXPECT_TRUE(b.voxels.empty());
    EXPECT_EQ(b.bricked->isCompact(), v != &fraction);
    for (std::int64_t k = 0; k < 9; ++k)
      for (std::int64_t j = 0; j < 10; ++j)
        for (std::int64_t i = 0; i < 19; ++i) ASSERT_EQ(b.at(i, j, k), v->at(i, j, k));
    std::vector<float> visited;
    forEachVoxelValue(b, [&](float x) { visited.push_back(x); });
    EXPECT_EQ(visited, v->voxels);
    EXPECT_EQ(linearCopy(*b.bricked, grid).voxels, v->voxels);
    for (int s : {2, 8}) {
      const MacrocellGrid fromBricks = buildMacrocellGrid(b, s),
                          fromFloat = buildMacrocellGrid(*v, s);
      EXPECT_EQ(fromBricks.lowUnits, fromFloat.lowUnits);
      EXPECT_EQ(fromBricks.highUnits, fromFloat.highUnits);
    }
    // Counted (int16) or copied (float), the same percentiles as of the float voxels.
    EXPECT_EQ(percentilesOfNonZero(b, fractions), percentilesOfNonZero(v->voxels, fractions));
    // A copy of the bricks made from the bricks is the same.
    expectSameBricks(makeBricked(b), *b.bricked);
  }
}

TEST(BrickedStorage, PercentilesOfALargeVolumeStrideAlikeInBothForms) {
  // Over 4M voxels: every second voxel is looked at, across rows of odd length.
  const Grid grid = Grid::make({201, 200, 101}, Mat4::identity());
  const Volume v = test::makeVolume(
      grid, [](double i, double j, double k) { return double((int(i * 7 + j * 13 + k) % 997)); });
  const double fractions[3] = {0.02, 0.5, 0.99};
  EXPECT_EQ(percentilesOfNonZero(heldAsBricks(v), fractions),
            percentilesOfNonZero(v.voxels, fractions));
}

TEST(BrickedStorage, BricksFromAFileEqualBricksFromItsFloatConversion) {
  const std::string dir = test::scratchDir("bricked_storage");
  struct Case {
    io::DataType type;
    double slope, inter;
  };
  // int16 as it is; uint16 over 32767 (an offset); scaled int16 with fractions (float bricks);
  // float32 with NaN.
  for (const Case c : {Case{io::DataType::Int16, 0, 0}, Case{io::DataType::UInt16, 0, 0},
                       Case{io::DataType::Int16, 0.5, 3}, Case{io::DataType::Float32, 0, 0}}) {
    io::NiftiWriteSpec spec;
    spec.dims = {11, 17, 10};
    spec.datatype = c.type;
    spec.sclSlope = c.slope;
    spec.sclInter = c.inter;
    std::vector<double> values;
    for (int i = 0; i < 11 * 17 * 10; ++i)
      values.push_back(c.type == io::DataType::UInt16 ? (i * 37) % 65000 : (i * 37) % 5000 - 2500);
    if (c.type == io::DataType::Float32) values[3] = std::nan("");
    const std::string path = dir + "/v" + std::to_string(int(c.type)) + ".nii";
    io::writeNifti(path, spec, test::encodeVoxels(values, c.type));
    const io::NiftiImage image = io::readNifti(path);
    Warnings w;
    const Volume asFloat = volumeFromImage(image, 0, gridFromHeader(image.header(), path, w));
    const BrickedVolume fromFile = makeBricked(image, 0);
    expectSameBricks(fromFile, makeBricked(asFloat));
    EXPECT_EQ(fromFile.isCompact(), c.slope == 0 && c.type != io::DataType::Float32) << int(c.type);
  }
}

}  // namespace
}  // namespace boldray
