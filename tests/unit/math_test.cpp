#include <gtest/gtest.h>

#include "boldray/util/checked.h"
#include "boldray/util/math.h"

namespace boldray {
namespace {

TEST(Math, InverseAffineRoundTripsPoints) {
  Mat4 worldFromVoxel = Mat4::identity();
  worldFromVoxel.m = {
      {{-2.0, 0.1, 0.0, 117.8}, {0.05, 1.97, -0.36, -35.7}, {0.0, 0.32, 2.17, -7.2}, {0, 0, 0, 1}}};
  const auto voxelFromWorld = inverseAffine(worldFromVoxel);
  ASSERT_TRUE(voxelFromWorld);
  const Vec3 posVoxel{12.25, -3.5, 40.0};
  const Vec3 back = voxelFromWorld->transformPoint(worldFromVoxel.transformPoint(posVoxel));
  EXPECT_NEAR(back.x, posVoxel.x, 1e-12);
  EXPECT_NEAR(back.y, posVoxel.y, 1e-12);
  EXPECT_NEAR(back.z, posVoxel.z, 1e-12);
  EXPECT_LT(maxAbsDifference(worldFromVoxel * *voxelFromWorld, Mat4::identity()), 1e-12);
}

TEST(Math, InverseAffineTakesEveryPermutationOfTheAxes) {
  // A file stored with its voxel axes permuted has its entries off the diagonal, anywhere: each
  // of the six permutations (with both signs) is regular and inverts.
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& order : orders)
    for (double sign : {1.0, -1.0}) {
      Mat4 worldFromVoxel = Mat4::identity();
      worldFromVoxel.m = {{{0, 0, 0, 10}, {0, 0, 0, -20}, {0, 0, 0, 30}, {0, 0, 0, 1}}};
      for (int row = 0; row < 3; ++row)
        worldFromVoxel.m[row][order[row]] = sign * (0.9 + row * 0.25);
      const auto voxelFromWorld = inverseAffine(worldFromVoxel);
      ASSERT_TRUE(voxelFromWorld) << order[0] << order[1] << order[2] << " sign " << sign;
      EXPECT_LT(maxAbsDifference(worldFromVoxel * *voxelFromWorld, Mat4::identity()), 1e-12);
    }
}

TEST(Math, InverseAffineRejectsSingularAndNonFinite) {
  Mat4 singular = Mat4::identity();
  singular.m[2][2] = 0;
  EXPECT_FALSE(inverseAffine(singular));
  Mat4 nan = Mat4::identity();
  nan.m[0][1] = std::nan("");
  EXPECT_FALSE(inverseAffine(nan));
  // Tiny but regular voxels are legitimate.
  EXPECT_TRUE(inverseAffine(Mat4::scale({1e-3, 1e-3, 1e-3})));
}

TEST(Math, CheckedArithmeticDetectsOverflow) {
  EXPECT_EQ(checkedMul(1 << 20, 1 << 20).value(), std::int64_t{1} << 40);
  EXPECT_FALSE(checkedMul(std::int64_t{1} << 40, std::int64_t{1} << 30));
  EXPECT_FALSE(checkedAdd(INT64_MAX, 1));
}

}  // namespace
}  // namespace boldray
