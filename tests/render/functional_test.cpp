// Functional and combined modes: activity = current − baseline, threshold, magnitude colour,
// colours added per sample; preload and on-demand storage render identical images.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/cpu/reference_stages.h"
#include "boldray/volume/functional_series.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

constexpr int kEdge = 20;

/// Anatomy (value 100 in window [0,200]) and a functional pair with current − baseline = delta.
test::TestScene activityCube(double delta) {
  test::TestScene t;
  const Grid grid = test::centredGrid(kEdge);
  t.anatomy = test::makeVolume(grid, [](double, double, double) { return 100.0; });
  // The functional volumes have their own, coarser grid covering the same box.
  const Grid funcGrid = test::centredGrid(kEdge / 4, 4.0);
  t.baseline = test::makeVolume(funcGrid, [](double, double, double) { return 500.0; });
  t.current = test::makeVolume(funcGrid, [&](double, double, double) { return 500.0 + delta; });
  t.link();
  t.scene.anatomy.window = {0, 200};
  t.scene.anatomy.opacityScale = 0.05;
  t.scene.functional.threshold = 10;
  t.scene.functional.maxMagnitude = 60;
  t.scene.functional.opacityScale = 0.2;
  return t;
}

RenderParams params(RenderMode mode) {
  RenderParams p;
  p.mode = mode;
  p.terminateAt = 1.0;
  return p;
}

TEST(FunctionalMode, ColourIsRedTimesNormalizedMagnitude) {
  cpu::ReferenceRenderer r;
  for (double delta : {30.0, -30.0}) {  // the paper shows magnitude: sign does not matter here
    test::TestScene t = activityCube(delta);
    const Frame f =
        test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
    const double m = 30.0 / 60.0, a = 0.2 * m;
    const double A = 1 - std::pow(1 - a, kEdge);
    const float* px = f.pixel(16, 16);
    EXPECT_NEAR(px[3], A, 1e-5) << delta;
    EXPECT_NEAR(px[0], m * A, 1e-5) << delta;  // red map at m is (m, 0, 0)
    EXPECT_NEAR(px[1], 0.0, 1e-7);
    EXPECT_NEAR(px[2], 0.0, 1e-7);
  }
}

TEST(FunctionalMode, ActivityBelowThresholdShowsNothing) {
  cpu::ReferenceRenderer r;
  test::TestScene t = activityCube(9.5);
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
  for (float v : f.rgba) ASSERT_EQ(v, 0.0f);
  t.scene.functional.threshold = 9;
  const Frame g = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
  EXPECT_GT(g.pixel(16, 16)[3], 0.0f);
}

TEST(FunctionalMode, TransparentThresholdFadesSmoothlyToZeroAtItsFloor) {
  // Threshold 10, floor 0.5: nothing up to 5, then opacity·smoothstep((|a| − 5) / 5) up to 10,
  // the hard rule from 10 on — a ramp of activity gives that curve, for both signs.
  cpu::ReferenceRenderer r;
  for (double delta : {3.0, 5.0, 6.0, 7.5, 9.0, 9.99, 10.0, 30.0, -7.5}) {
    test::TestScene t = activityCube(delta);
    t.scene.functional.thresholdFloor = 0.5;
    const Frame f =
        test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
    const double magnitude = std::abs(delta), m = magnitude / 60.0;
    const double s = std::clamp((magnitude - 5.0) / 5.0, 0.0, 1.0);
    const double a = 0.2 * m * (magnitude >= 10 ? 1.0 : s * s * (3 - 2 * s));
    EXPECT_NEAR(f.pixel(16, 16)[3], 1 - std::pow(1 - a, kEdge), 1e-5) << delta;
    EXPECT_NEAR(f.pixel(16, 16)[0], m * (1 - std::pow(1 - a, kEdge)), 1e-5) << delta;
  }
  // Continuous at the threshold: just below it is the hard rule's value, within the slope.
  test::TestScene below = activityCube(9.999), at = activityCube(10.0);
  below.scene.functional.thresholdFloor = at.scene.functional.thresholdFloor = 0.5;
  const auto alphaOf = [&](test::TestScene& t) {
    return test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional))
        .pixel(16, 16)[3];
  };
  EXPECT_NEAR(alphaOf(below), alphaOf(at), 1e-4);
}

TEST(FunctionalMode, DualCodingTakesOpacityFromTheMapAndColourFromTheActivity) {
  // Opacity map z over the box, ramp 1..3: opacity 0.2 · clamp((|z| − 1) / 2); colour at m.
  cpu::ReferenceRenderer r;
  for (double z : {0.5, 1.0, 2.0, -2.5, 3.0, 8.0}) {
    test::TestScene t = activityCube(30);
    const Volume map =
        test::makeVolume(test::centredGrid(7, 3.0), [&](double, double, double) { return z; });
    t.scene.functional.opacityMap = &map;
    t.scene.functional.opacityLow = 1;
    t.scene.functional.opacityHigh = 3;
    const Frame f =
        test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
    const double a = 0.2 * std::clamp((std::abs(z) - 1) / 2, 0.0, 1.0);
    const double A = 1 - std::pow(1 - a, kEdge), m = 30.0 / 60.0;
    EXPECT_NEAR(f.pixel(16, 16)[3], A, 1e-5) << z;
    EXPECT_NEAR(f.pixel(16, 16)[0], m * A, 1e-5) << z;  // the red map at m: colour from activity
  }
  // Outside the map there is no opacity: a map covering the far half of the box along the
  // view axis (y) gives opacity to the 10 samples there alone.
  test::TestScene t = activityCube(30);
  Grid half = test::centredGrid(kEdge, 1.0);
  half.dims[1] = kEdge / 2;
  half = Grid::make(half.dims, half.worldFromVoxel);
  const Volume map = test::makeVolume(half, [](double, double, double) { return 5.0; });
  t.scene.functional.opacityMap = &map;
  t.scene.functional.opacityLow = 0;
  t.scene.functional.opacityHigh = 1;
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
  EXPECT_NEAR(f.pixel(16, 16)[3], 1 - std::pow(0.8, kEdge / 2), 1e-5);
}

TEST(FunctionalMode, MagnitudeSaturatesAtMaxMagnitude) {
  cpu::ReferenceRenderer r;
  test::TestScene t = activityCube(600);
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Functional));
  EXPECT_NEAR(f.pixel(16, 16)[3], 1 - std::pow(0.8, kEdge), 1e-5);
}

TEST(CombinedMode, AddsBothLayersColoursPerSample) {
  cpu::ReferenceRenderer r;
  test::TestScene t = activityCube(30);
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Combined));
  // Per sample: anatomy α_s = 0.05 colour 0.5 gray; activity α_f = 0.1 colour (0.5, 0, 0).
  const double as = 0.05, af = 0.1, a = as + af;
  const double A = 1 - std::pow(1 - a, kEdge);
  const double red = (as * 0.5 + af * 0.5) / a, green = as * 0.5 / a;
  const float* px = f.pixel(16, 16);
  EXPECT_NEAR(px[3], A, 1e-5);
  EXPECT_NEAR(px[0], red * A, 1e-5);
  EXPECT_NEAR(px[1], green * A, 1e-5);
  EXPECT_NEAR(px[2], green * A, 1e-5);
  // Structural mode ignores the activity.
  const Frame s = test::renderWith(r, t.scene, test::axisCamera(), params(RenderMode::Structural));
  EXPECT_NEAR(s.pixel(16, 16)[3], 1 - std::pow(1 - as, kEdge), 1e-5);
}

TEST(CombinedMode, FunctionalOutsideItsBoxContributesNothing) {
  test::TestScene t = activityCube(30);
  const cpu::Resampled inside = cpu::resample(t.scene, RenderMode::Combined, {0, 0, 0});
  EXPECT_NEAR(inside.activity, 30, 1e-4);
  // Shift the functional grid 100 mm to the right: the anatomy is still there, the activity not.
  Mat4 moved = t.current.grid.worldFromVoxel;
  moved.m[0][3] += 100;
  t.current.grid = t.baseline.grid = Grid::make(t.current.grid.dims, moved);
  const cpu::Resampled outside = cpu::resample(t.scene, RenderMode::Combined, {0, 0, 0});
  EXPECT_TRUE(outside.anatomyInside);
  EXPECT_EQ(outside.activity, 0.0);
}

/// A 4D run on disk: voxel value = 1000 + 10·t + x (so every time point differs).
std::string writeRun(const std::string& dir, std::int64_t timePoints,
                     io::DataType datatype = io::DataType::Int16) {
  io::NiftiWriteSpec spec;
  spec.dims = {5, 5, 5, timePoints};
  spec.datatype = datatype;
  spec.worldFromVoxel = test::centredGrid(5, 4.0).worldFromVoxel;
  spec.repetitionTimeSeconds = 2;
  std::vector<double> v;
  for (std::int64_t t = 0; t < timePoints; ++t)
    for (int i = 0; i < 125; ++i) v.push_back(1000 + 10.0 * static_cast<double>(t) + i % 5);
  const std::string path = dir + "/run.nii.gz";
  io::writeNifti(path, spec, test::encodeVoxels(v, spec.datatype));
  return path;
}

TEST(FunctionalSeries, BaselineIsTheMeanOfTheFirstNVolumes) {
  const std::string path = writeRun(test::scratchDir("baseline"), 6);
  Warnings w;
  FunctionalSeries run = FunctionalSeries::load(path, TimePointStorage::OnDemand, w);
  EXPECT_EQ(run.timePoints(), 6);
  EXPECT_DOUBLE_EQ(run.timeOfSeconds(3), 6.0);
  const Volume first = run.meanVolume(0, 1);
  const Volume mean3 = run.meanVolume(0, 3);
  EXPECT_FLOAT_EQ(first.voxels[7], 1002.0f);
  EXPECT_FLOAT_EQ(mean3.voxels[7], 1012.0f);  // mean of 1002, 1012, 1022
  EXPECT_THROW(run.meanVolume(4, 3), Error);
  EXPECT_THROW(run.volumeAt(6), Error);
}

TEST(FunctionalSeries, PreloadAndOnDemandRenderIdenticalImages) {
  for (const io::DataType type :
       {io::DataType::Int16, io::DataType::Float32, io::DataType::Float64}) {
    const std::string path =
        writeRun(test::scratchDir("storage" + std::to_string(int(type))), 4, type);
    Warnings w;
    FunctionalSeries preload = FunctionalSeries::load(path, TimePointStorage::Preload, w);
    FunctionalSeries onDemand = FunctionalSeries::load(path, TimePointStorage::OnDemand, w);
    test::TestScene t = activityCube(0);
    t.baseline = preload.meanVolume(0, 1);
    t.scene.functional.threshold = 5;
    t.scene.functional.maxMagnitude = 30;
    cpu::ReferenceRenderer r;
    OrbitCamera cam = test::axisCamera();
    cam.azimuthDeg = 25;
    for (std::int64_t time : {1, 3, 2}) {
      t.scene.functional.current = &preload.volumeAt(time);
      const Frame a = test::renderWith(r, t.scene, cam, params(RenderMode::Combined));
      t.scene.functional.current = &onDemand.volumeAt(time);
      const Frame b = test::renderWith(r, t.scene, cam, params(RenderMode::Combined));
      EXPECT_EQ(a.rgba, b.rgba) << "time point " << time;
      EXPECT_GT(a.pixel(16, 16)[0], a.pixel(16, 16)[1]) << "activity shows in red";
      // The thread-safe copy is the same volume.
      EXPECT_EQ(preload.convertedVolume(time).voxels, onDemand.volumeAt(time).voxels);
      const std::int64_t other = (time + 1) % 4;
      EXPECT_EQ(onDemand.convertedVolume(other).voxels, preload.volumeAt(other).voxels);
    }
    // Memory: int16 and float32 voxels are kept as they are (4 time points × 125 voxels, plus
    // the one float time point converted for display); float64 ones preloaded as float32.
    const std::int64_t floatVolume = 125 * 4;
    const std::int64_t stored = 4 * 125 * io::bytesPerVoxel(type);
    EXPECT_EQ(preload.heldBytes(), std::min(stored, 4 * floatVolume) + floatVolume) << int(type);
    // On demand from a .nii.gz: the file's index (one 32 KiB access point for so small a run)
    // and the time point converted, never the voxels.
    EXPECT_GE(onDemand.heldBytes() - floatVolume, 32768) << int(type);
    EXPECT_LT(onDemand.heldBytes() - floatVolume, 32768 + 256) << int(type);
  }
}

}  // namespace
}  // namespace boldray
