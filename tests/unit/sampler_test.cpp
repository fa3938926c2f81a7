// Resample stage: trilinear interpolation on analytic volumes.

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace boldray {
namespace {

Grid anisotropicGrid() {
  Mat4 worldFromVoxel = Mat4::identity();
  worldFromVoxel.m = {{{-1.5, 0, 0, 10}, {0, 2.0, 0, -20}, {0, 0, 3.0, 5}, {0, 0, 0, 1}}};
  return Grid::make({9, 7, 5}, worldFromVoxel);
}

TEST(Sampler, TrilinearReproducesALinearRampExactly) {
  const Grid grid = anisotropicGrid();
  auto ramp = [](double i, double j, double k) { return 3.0 * i - 2.0 * j + 5.0 * k + 7.0; };
  const Volume v = test::makeVolume(grid, ramp);
  for (double x : {0.0, 0.3, 3.7, 8.0})
    for (double y : {0.0, 1.25, 5.9, 6.0})
      for (double z : {0.0, 0.5, 2.2, 4.0}) {
        double value = 0;
        ASSERT_TRUE(sampleTrilinear(v, {x, y, z}, value));
        EXPECT_NEAR(value, ramp(x, y, z), 1e-4) << x << "," << y << "," << z;
      }
}

TEST(Sampler, ReproducesARampGivenInWorldCoordinates) {
  // A field linear in world mm is linear in voxels too: sampling through voxelFromWorld
  // must return the world formula.
  const Grid grid = anisotropicGrid();
  auto field = [](Vec3 p) { return 0.5 * p.x + 0.25 * p.y - p.z; };
  const Volume v = test::makeVolume(grid, [&](double i, double j, double k) {
    return field(grid.worldFromVoxel.transformPoint({i, j, k}));
  });
  const Vec3 posWorld{4.1, -12.3, 11.0};
  double value = 0;
  ASSERT_TRUE(sampleTrilinear(v, grid.voxelFromWorld.transformPoint(posWorld), value));
  EXPECT_NEAR(value, field(posWorld), 1e-4);
}

TEST(Sampler, ClampsInsideTheHalfVoxelBorderAndRejectsOutside) {
  const Grid grid = anisotropicGrid();
  const Volume v = test::makeVolume(grid, [](double i, double, double) { return i; });
  double value = -1;
  ASSERT_TRUE(sampleTrilinear(v, {-0.5, 3, 2}, value));
  EXPECT_EQ(value, 0.0);
  ASSERT_TRUE(sampleTrilinear(v, {8.5, 3, 2}, value));
  EXPECT_EQ(value, 8.0);
  EXPECT_FALSE(sampleTrilinear(v, {-0.51, 3, 2}, value));
  EXPECT_FALSE(sampleTrilinear(v, {8.51, 3, 2}, value));
  EXPECT_FALSE(sampleTrilinear(v, {4, 3, 4.6}, value));
  EXPECT_FALSE(sampleTrilinear(v, {std::nan(""), 3, 2}, value));
}

}  // namespace
}  // namespace boldray
