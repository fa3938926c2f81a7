// Resample stage: trilinear interpolation on analytic volumes.

#include <gtest/gtest.h>

#include "boldray/volume/bricked_volume.h"
#include "boldray/volume/macrocell_grid.h"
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

TEST(BrickedVolume, IntegerVoxelsAreStoredExactlyAsInt16AndOthersAsFloat) {
  const Grid grid = Grid::make({19, 10, 9}, Mat4::identity());
  auto expectEveryVoxel = [&](const Volume& v, const BrickedVolume& b) {
    for (std::int64_t k = 0; k < 9; ++k)
      for (std::int64_t j = 0; j < 10; ++j)
        for (std::int64_t i = 0; i < 19; ++i) {
          const auto at = static_cast<std::size_t>(b.index(i, j, k));
          const float stored = b.isCompact() ? b.compact[at] + b.compactOffset : b.values[at];
          ASSERT_EQ(stored, v.at(i, j, k)) << i << "," << j << "," << k;
        }
  };
  // Signed 16-bit values: kept as they are.
  const Volume signed16 =
      test::makeVolume(grid, [](double i, double j, double k) { return i * 97 - j * 3001 + k; });
  const BrickedVolume a = makeBricked(signed16);
  EXPECT_TRUE(a.isCompact());
  EXPECT_EQ(a.compactOffset, 0.0f);
  EXPECT_TRUE(a.values.empty());
  expectEveryVoxel(signed16, a);
  // An unsigned 16-bit range (0 … 60000) fits with an offset.
  const Volume unsigned16 = test::makeVolume(
      grid, [](double i, double j, double k) { return i == 18 && j == 9 && k == 8 ? 60000 : i; });
  const BrickedVolume u = makeBricked(unsigned16);
  EXPECT_TRUE(u.isCompact());
  expectEveryVoxel(unsigned16, u);
  // Fractions, NaN, a range wider than 16 bits, or the caller's choice: float.
  Volume fraction = signed16, withNan = signed16, wide = signed16;
  fraction.voxels[5] += 0.5f;
  withNan.voxels[7] = std::nanf("");
  wide.voxels[0] = -40000, wide.voxels[1] = 40000;
  for (const Volume* v : {&fraction, &wide}) {
    const BrickedVolume f = makeBricked(*v);
    EXPECT_FALSE(f.isCompact());
    expectEveryVoxel(*v, f);
  }
  EXPECT_FALSE(makeBricked(withNan).isCompact());
  EXPECT_FALSE(makeBricked(signed16, false).isCompact());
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

namespace boldray {
namespace {

TEST(MacrocellGrid, EachCellBoundsEverySampleItsFootprintCanReturn) {
  // Brute force: every trilinear sample in cell c reads voxels [c·s − 1, c·s + s] (clamped).
  const Grid grid = Grid::make({13, 9, 7}, Mat4::identity());
  std::uint64_t state = 12345;
  const Volume v = test::makeVolume(grid, [&](double, double, double) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 40) / 1e3;
  });
  Volume withNan = v;
  withNan.voxels[17] = std::nanf("");
  for (int s : {2, 4, 8}) {
    const MacrocellGrid g = buildMacrocellGrid(withNan, s);
    ASSERT_EQ(g.cells[0], (13 + s - 1) / s);
    for (std::int64_t cz = 0; cz < g.cells[2]; ++cz)
      for (std::int64_t cy = 0; cy < g.cells[1]; ++cy)
        for (std::int64_t cx = 0; cx < g.cells[0]; ++cx) {
          float mn = INFINITY, mx = -INFINITY;
          for (std::int64_t k = std::max<std::int64_t>(0, cz * s - 1);
               k <= std::min<std::int64_t>(6, cz * s + s); ++k)
            for (std::int64_t j = std::max<std::int64_t>(0, cy * s - 1);
                 j <= std::min<std::int64_t>(8, cy * s + s); ++j)
              for (std::int64_t i = std::max<std::int64_t>(0, cx * s - 1);
                   i <= std::min<std::int64_t>(12, cx * s + s); ++i) {
                const float x = withNan.at(i, j, k);
                if (std::isnan(x)) continue;
                mn = std::min(mn, x);
                mx = std::max(mx, x);
              }
          const auto c = static_cast<std::size_t>(g.index(cx, cy, cz));
          // Rounded outward, by less than one unit.
          EXPECT_LE(g.low(c), mn) << s << " cell " << cx << "," << cy << "," << cz;
          EXPECT_GT(g.low(c) + g.unit, mn) << s << " cell " << cx << "," << cy << "," << cz;
          EXPECT_GE(g.high(c), mx) << s << " cell " << cx << "," << cy << "," << cz;
          EXPECT_LT(g.high(c) - g.unit, mx) << s << " cell " << cx << "," << cy << "," << cz;
        }
  }
  // The difference grid is the grid of the difference.
  const Volume zero = test::makeVolume(grid, [](double, double, double) { return 1.5; });
  Volume diff = v;
  for (float& x : diff.voxels) x -= 1.5f;
  const MacrocellGrid a = buildDifferenceMacrocellGrid(v, zero, 4), b = buildMacrocellGrid(diff, 4);
  EXPECT_EQ(a.lowUnits, b.lowUnits);
  EXPECT_EQ(a.highUnits, b.highUnits);
  EXPECT_EQ(a.unit, b.unit);
}

TEST(MacrocellGrid, RangesKeepTheirBoundsAtEveryScale) {
  constexpr float kInf = INFINITY;
  for (const float scale : {1e-6f, 1.0f, 3.7f, 4095.0f, 1e9f}) {
    const std::vector<float> low{-scale, 0.3f * scale, kInf, -kInf, 0.0f, -0.7f * scale};
    const std::vector<float> high{scale, 0.31f * scale, -kInf, kInf, 0.0f, 1e-3f * scale};
    MacrocellGrid g;
    g.setRanges(low, high);
    EXPECT_GE(g.unit * float(MacrocellGrid::kInfinite - 1), scale) << scale;
    EXPECT_LT(g.unit * float(MacrocellGrid::kInfinite - 1) / 2, scale) << "unit as fine as fits";
    for (std::size_t c = 0; c < low.size(); ++c) {
      EXPECT_LE(g.low(c), low[c]) << scale << " cell " << c;
      EXPECT_GE(g.high(c), high[c]) << scale << " cell " << c;
      if (std::isfinite(low[c])) {
        EXPECT_GT(g.low(c) + g.unit, low[c]) << scale << " cell " << c;
      }
      if (std::isfinite(high[c])) {
        EXPECT_LT(g.high(c) - g.unit, high[c]) << scale << " cell " << c;
      }
    }
    // An empty cell (all voxels NaN) stays empty; infinities stay infinite.
    EXPECT_EQ(g.low(2), kInf);
    EXPECT_EQ(g.high(2), -kInf);
    EXPECT_EQ(g.low(3), -kInf);
    EXPECT_EQ(g.high(3), kInf);
    EXPECT_EQ(g.low(4), 0.0f);
    EXPECT_EQ(g.high(4), 0.0f);
  }
}

}  // namespace
}  // namespace boldray
