// Analytic cases for the reference ray caster: formulas for every expected pixel.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/cpu/reference_stages.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

constexpr int kN = 20;  // cube edge in voxels (= mm)

test::TestScene constantCube(double value) {
  test::TestScene t;
  t.anatomy =
      test::makeVolume(test::centredGrid(kN), [&](double, double, double) { return value; });
  t.link();
  t.scene.anatomy.window = {0, 200};
  t.scene.anatomy.opacityScale = 0.1;
  return t;
}

RenderParams paperParams() {
  RenderParams p;
  p.terminateAt = 1.0;
  return p;
}

TEST(RaySetup, EntersAndExitsTheOrientedBox) {
  const Grid grid = test::centredGrid(kN);
  const cpu::RaySegment seg = cpu::setupRay({{0, 100, 0}, {0, -1, 0}}, grid);
  ASSERT_TRUE(seg.hit);
  EXPECT_NEAR(seg.tEnterMm, 90, 1e-9);
  EXPECT_NEAR(seg.tExitMm, 110, 1e-9);
  EXPECT_FALSE(cpu::setupRay({{0, 100, 30}, {0, -1, 0}}, grid).hit);
  EXPECT_FALSE(cpu::setupRay({{0, 100, 0}, {0, 1, 0}}, grid).hit);  // box behind the eye
}

TEST(ReferenceRenderer, ConstantSlabGivesOneMinusTransmittancePowerN) {
  test::TestScene t = constantCube(100);  // window centre: Gaussian peak, α = opacityScale
  cpu::ReferenceRenderer r;
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), paperParams());
  const float* px = f.pixel(16, 16);
  const double a = 0.1;
  const double expected = 1 - std::pow(1 - a, kN);
  EXPECT_NEAR(px[3], expected, 1e-5);
  // Gray at the window centre is 0.5: C = 0.5 · A.
  EXPECT_NEAR(px[0], 0.5 * expected, 1e-5);
  EXPECT_NEAR(px[1], 0.5 * expected, 1e-5);
}

TEST(ReferenceRenderer, ValuesOutsideTheWindowAreTransparent) {
  test::TestScene t = constantCube(250);
  cpu::ReferenceRenderer r;
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), paperParams());
  for (float v : f.rgba) ASSERT_EQ(v, 0.0f);
}

TEST(ReferenceRenderer, RayThatMissesGetsTheBackground) {
  test::TestScene t = constantCube(100);
  cpu::ReferenceRenderer r;
  RenderParams p = paperParams();
  p.background = {0.2f, 0.4f, 0.6f};
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), p);
  const float* corner = f.pixel(0, 0);  // 100 mm away with a 30° field: 26 mm off axis, outside
  EXPECT_FLOAT_EQ(corner[0], 0.2f);
  EXPECT_FLOAT_EQ(corner[1], 0.4f);
  EXPECT_FLOAT_EQ(corner[2], 0.6f);
  EXPECT_FLOAT_EQ(corner[3], 0.0f);
  // The centre is the slab composited over the background.
  const float* centre = f.pixel(16, 16);
  const double A = 1 - std::pow(0.9, kN);
  EXPECT_NEAR(centre[2], 0.5 * A + (1 - A) * 0.6, 1e-5);
}

TEST(ReferenceRenderer, EarlyTerminationStopsAtTerminateAt) {
  test::TestScene t = constantCube(100);
  t.scene.anatomy.opacityScale = 0.5;
  cpu::ReferenceRenderer r;
  RenderParams p;
  p.terminateAt = 0.9;
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), p);
  // 1 − 0.5^k first reaches 0.9 at k = 4: 0.9375, not 1 − 0.5^20.
  EXPECT_NEAR(f.pixel(16, 16)[3], 0.9375, 1e-6);
  p.terminateAt = 1.0;
  EXPECT_NEAR(test::renderWith(r, t.scene, test::axisCamera(), p).pixel(16, 16)[3],
              1 - std::pow(0.5, kN), 1e-6);
}

TEST(ReferenceRenderer, OpacityCorrectionMakesStepOneAndTwoAgree) {
  cpu::ReferenceRenderer r;
  // Constant slab: exact, since (1 − α′)^(n/2) = (1 − α)^n.
  test::TestScene cube = constantCube(100);
  RenderParams p1 = paperParams(), p2 = paperParams();
  p2.stepVoxels = 2;
  const Frame c1 = test::renderWith(r, cube.scene, test::axisCamera(), p1);
  const Frame c2 = test::renderWith(r, cube.scene, test::axisCamera(), p2);
  EXPECT_NEAR(c1.pixel(16, 16)[3], c2.pixel(16, 16)[3], 1e-6);

  // A smooth blob seen obliquely: sampling error only. Stated tolerance: mean |Δ| ≤ 1/255 and
  // max |Δ| ≤ 6/255 per channel — while without correction the images differ far more.
  test::TestScene blob;
  blob.anatomy = test::makeVolume(test::centredGrid(40), [](double i, double j, double k) {
    const double d2 = (i - 19.5) * (i - 19.5) + (j - 19.5) * (j - 19.5) + (k - 19.5) * (k - 19.5);
    return 200 * std::exp(-d2 / (2 * 9.0 * 9.0));
  });
  blob.link();
  blob.scene.anatomy.window = {20, 200};
  blob.scene.anatomy.opacityScale = 0.08;
  OrbitCamera cam = test::axisCamera();
  cam.azimuthDeg = 30;
  cam.elevationDeg = 20;
  cam.distanceMm = 160;
  auto compare = [&](bool correction, double& mean, double& max) {
    RenderParams a = paperParams(), b = paperParams();
    b.stepVoxels = 2;
    a.opacityCorrection = b.opacityCorrection = correction;
    const Frame fa = test::renderWith(r, blob.scene, cam, a, 65);
    const Frame fb = test::renderWith(r, blob.scene, cam, b, 65);
    mean = max = 0;
    for (std::size_t i = 0; i < fa.rgba.size(); ++i) {
      const double d = std::abs(fa.rgba[i] - fb.rgba[i]);
      mean += d;
      max = std::max(max, d);
    }
    mean /= static_cast<double>(fa.rgba.size());
  };
  double mean = 0, max = 0;
  compare(true, mean, max);
  EXPECT_LE(mean, 1.0 / 255);
  EXPECT_LE(max, 6.0 / 255);
  double meanOff = 0, maxOff = 0;
  compare(false, meanOff, maxOff);
  EXPECT_GT(maxOff, 4 * max) << "without correction step 2 must be visibly lighter";
}

TEST(Renderers, ImageDoesNotDependOnThreads) {
  // One thread against all of them (tbb::global_control caps the pool), for both CPU backends:
  // the tiles a thread takes must not change a pixel.
  test::TestScene t = constantCube(120);
  t.scene.anatomy.shading = true;
  OrbitCamera cam = test::axisCamera();
  cam.azimuthDeg = 40;
  cam.elevationDeg = 20;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (Renderer* r : {static_cast<Renderer*>(&reference), static_cast<Renderer*>(&fast)}) {
    Frame one;
    {
      tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
      one = test::renderWith(*r, t.scene, cam, {}, 67);
    }
    tbb::global_control many(tbb::global_control::max_allowed_parallelism, 8);
    const Frame all = test::renderWith(*r, t.scene, cam, {}, 67);
    EXPECT_EQ(one.rgba, all.rgba) << r->name();
    EXPECT_GT(*std::max_element(one.rgba.begin(), one.rgba.end()), 0.1f) << "a picture";
  }
}

TEST(ReferenceRenderer, NanVoxelsAreNoDataAndTransparent) {
  // The near half (y > 0 in world: voxel j ≥ 10) is NaN: the ray crosses only 10 real samples.
  test::TestScene t = constantCube(100);
  for (std::int64_t k = 0; k < kN; ++k)
    for (std::int64_t j = kN / 2; j < kN; ++j)
      for (std::int64_t i = 0; i < kN; ++i)
        t.anatomy.voxels[static_cast<std::size_t>(i + kN * (j + kN * k))] = std::nanf("");
  cpu::ReferenceRenderer r;
  const Frame f = test::renderWith(r, t.scene, test::axisCamera(), paperParams());
  // Samples straddling the NaN boundary interpolate with NaN: also transparent (9 remain).
  EXPECT_NEAR(f.pixel(16, 16)[3], 1 - std::pow(0.9, 9), 1e-5);
  const Window w = defaultWindow(t.anatomy, 0, 0);
  EXPECT_TRUE(std::isfinite(w.min) && std::isfinite(w.max));
}

TEST(ReferenceRenderer, RgbAnatomyIsShownInItsOwnColours) {
  // An RGB file: pure red voxels. Opacity from the luminance, colour from the voxels. The fast
  // renderer has no RGB path: it hands RGB scenes to the reference (fast_renderer.h), so the
  // second pass checks that hand-over, not a second implementation.
  const std::string dir = test::scratchDir("rgb");
  io::NiftiWriteSpec spec;
  spec.dims = {kN, kN, kN};
  spec.datatype = io::DataType::Rgb24;
  spec.worldFromVoxel = test::centredGrid(kN).worldFromVoxel;
  std::vector<std::uint8_t> rgb;
  for (int i = 0; i < kN * kN * kN; ++i) rgb.insert(rgb.end(), {255, 0, 0});
  io::writeNifti(dir + "/red.nii", spec, rgb);
  Warnings w;
  test::TestScene t;
  t.anatomy = loadStructuralVolume(dir + "/red.nii", w);
  const auto channels = loadColourChannels(dir + "/red.nii", t.anatomy.grid);
  t.link();
  for (int c = 0; c < 3; ++c) t.scene.anatomy.colourChannels[c] = &channels[c];
  const double luminance = 0.299 * 255;
  t.scene.anatomy.window = {0, 2 * luminance};  // luminance at the window centre: peak opacity
  t.scene.anatomy.opacityScale = 0.1;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (Renderer* r : {static_cast<Renderer*>(&reference), static_cast<Renderer*>(&fast)}) {
    const Frame f = test::renderWith(*r, t.scene, test::axisCamera(), paperParams());
    const double A = 1 - std::pow(0.9, kN);
    EXPECT_NEAR(f.pixel(16, 16)[0], A, 1e-4) << r->name();
    EXPECT_NEAR(f.pixel(16, 16)[1], 0.0, 1e-6) << r->name();
    EXPECT_NEAR(f.pixel(16, 16)[2], 0.0, 1e-6) << r->name();
  }
}

}  // namespace
}  // namespace boldray
