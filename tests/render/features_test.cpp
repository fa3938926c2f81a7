// Rendering features beyond the paper, on analytic scenes and against the reference: a clip
// plane removes exactly its half-space, a cutaway exactly its corner, the activity MIP is the
// maximum along the ray, and ± activation takes each sign's own map and threshold.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/cpu/reference_stages.h"
#include "boldray/engine/backends.h"
#include "boldray/volume/functional_series.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

constexpr int kSize = 41;

/// Every CPU backend of the engine's registry (the reference and the fast renderer today): every
/// check below holds for each, exactly in floats. GPU backends draw through a render target and
/// are held to the reference's pictures instead (gpu_vs_reference_test.cpp).
std::vector<std::unique_ptr<Renderer>> bothRenderers() {
  std::vector<std::unique_ptr<Renderer>> r;
  for (const std::string& name : engine::rendererNames()) {
    if (name == "auto" || name == "gpu") continue;  // gpu: needs a GL context; see above
    r.push_back(engine::makeRenderer(name));
    if (r.back()->rendersToGpuTarget()) r.pop_back();
  }
  EXPECT_GE(r.size(), 2u) << "the reference and the fast renderer at least";
  return r;
}

/// A 21³ cube of value 1 at the origin, gray, clearly translucent.
test::TestScene cubeScene() {
  test::TestScene t;
  t.anatomy = test::makeVolume(test::centredGrid(21), [](double, double, double) { return 1.0; });
  t.link();
  t.scene.anatomy.window = {0, 2};
  t.scene.anatomy.opacityScale = 0.05;
  return t;
}

/// The world x range a pixel's ray covers inside the cube.
std::pair<double, double> rayRange(const Grid& g, const CameraFrame& f, int x, int y, int axis) {
  const Ray ray = f.rayThroughPixel(x + 0.5, y + 0.5);
  const cpu::RaySegment s = cpu::setupRay(ray, g);
  if (!s.hit) return {1, -1};
  const double a = (ray.originWorld + ray.directionWorld * s.tEnterMm)[axis];
  const double b = (ray.originWorld + ray.directionWorld * s.tExitMm)[axis];
  return {std::min(a, b), std::max(a, b)};
}

void expectHalfSpaceRemoved(Renderer& renderer) {
  test::TestScene t = cubeScene();
  const OrbitCamera camera = test::axisCamera();
  RenderParams whole;
  RenderParams clipped = whole;
  clipped.clipPlanes = {{{1, 0, 0}, 0.0}};  // removes x > 0
  const Frame a = test::renderWith(renderer, t.scene, camera, whole, kSize);
  const Frame b = test::renderWith(renderer, t.scene, camera, clipped, kSize);
  const CameraFrame f = cameraFrame(camera, kSize, kSize);
  int removed = 0, kept = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const auto [lo, hi] = rayRange(t.anatomy.grid, f, x, y, 0);
      if (lo > hi) continue;
      if (lo > 0.01) {  // the whole ray is on the removed side: background
        EXPECT_EQ(b.pixel(x, y)[3], 0) << x << "," << y;
        EXPECT_GT(a.pixel(x, y)[3], 0.1);
        ++removed;
      } else if (hi < -0.01) {  // wholly kept: exactly as without the plane
        for (int c = 0; c < 4; ++c) EXPECT_EQ(a.pixel(x, y)[c], b.pixel(x, y)[c]) << x << "," << y;
        ++kept;
      } else if (lo < -0.5 && hi > 0.5) {  // crossing it well: partly removed
        EXPECT_LT(b.pixel(x, y)[3], a.pixel(x, y)[3]) << x << "," << y;
      }
    }
  EXPECT_GT(removed, 100);
  EXPECT_GT(kept, 100);
}

TEST(ClipPlanes, OnePlaneRemovesExactlyItsHalfSpace) {
  for (const auto& r : bothRenderers()) {
    SCOPED_TRACE(std::string(r->name()));
    expectHalfSpaceRemoved(*r);
  }
}

TEST(ClipPlanes, CutawayRemovesOnlyWhereEveryPlaneRemoves) {
  test::TestScene t = cubeScene();
  const OrbitCamera camera = test::axisCamera();
  RenderParams whole, cut;
  cut.clipPlanes = {{{1, 0, 0}, 0.0}, {{0, 0, 1}, 0.0}};  // the corner x > 0 and z > 0
  cut.cutaway = true;
  for (const auto& owner : bothRenderers()) {
    Renderer* r = owner.get();
    const Frame a = test::renderWith(*r, t.scene, camera, whole, kSize);
    const Frame b = test::renderWith(*r, t.scene, camera, cut, kSize);
    const CameraFrame f = cameraFrame(camera, kSize, kSize);
    int removed = 0, kept = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const auto [xlo, xhi] = rayRange(t.anatomy.grid, f, x, y, 0);
        const auto [zlo, zhi] = rayRange(t.anatomy.grid, f, x, y, 2);
        if (xlo > xhi) continue;
        if (xlo > 0.01 && zlo > 0.01) {
          EXPECT_EQ(b.pixel(x, y)[3], 0) << r->name() << " " << x << "," << y;
          ++removed;
        } else if (xhi < -0.01 || zhi < -0.01) {
          for (int c = 0; c < 4; ++c) EXPECT_EQ(a.pixel(x, y)[c], b.pixel(x, y)[c]);
          ++kept;
        }
      }
    EXPECT_GT(removed, 50) << r->name();
    EXPECT_GT(kept, 150) << r->name();
  }
}

TEST(Projection, ActivityMipIsTheMaximumAlongTheRay) {
  // Activity at voxel centres only varies along y (the view axis), so the centre ray samples
  // exactly the voxel values of its column (1 mm steps start half a step inside the box).
  test::TestScene t;
  const Grid g = test::centredGrid(21);
  t.anatomy = test::makeVolume(g, [](double, double, double) { return 0.0; });
  t.baseline = t.anatomy;
  t.current = test::makeVolume(g, [](double, double j, double) {
    return 3.0 * std::sin(0.9 * j) + (j == 6 ? 2.5 : 0.0);  // max at j = 6: 3 sin 5.4 + 2.5
  });
  t.link();
  Colormap hot = loadColormap("hot");
  t.scene.functional.colormap = &hot;
  t.scene.functional.threshold = 0.5;
  t.scene.functional.maxMagnitude = 4;
  t.scene.functional.opacityScale = 0.8;
  t.scene.functional.projection = Projection::Maximum;
  double expected = 0;
  for (int j = 0; j < 21; ++j)
    expected = std::max(expected, std::abs(3.0 * std::sin(0.9 * j) + (j == 6 ? 2.5 : 0.0)));
  const double m = std::min(1.0, expected / 4);
  const Rgb c = hot.lookup(m);
  RenderParams params;
  params.mode = RenderMode::Functional;
  const int centre = kSize / 2;
  for (const auto& owner : bothRenderers()) {
    Renderer* r = owner.get();
    const Frame f = test::renderWith(*r, t.scene, test::axisCamera(), params, kSize);
    const float* p = f.pixel(centre, centre);
    EXPECT_NEAR(p[3], 0.8 * m, 1e-5) << r->name();
    EXPECT_NEAR(p[0], 0.8 * m * c.r, 1e-5) << r->name();
    EXPECT_NEAR(p[1], 0.8 * m * c.g, 1e-5) << r->name();
    EXPECT_NEAR(p[2], 0.8 * m * c.b, 1e-5) << r->name();
  }
}

TEST(PlusMinus, EachSignTakesItsOwnMapAndThreshold) {
  // Left half of the box +2, right half −2 (world x), seen from anterior.
  test::TestScene t;
  const Grid g = test::centredGrid(21);
  t.anatomy = test::makeVolume(g, [](double, double, double) { return 0.0; });
  t.baseline = t.anatomy;
  t.current = test::makeVolume(g, [&](double i, double, double) { return i < 10 ? -2.0 : 2.0; });
  t.link();
  Colormap cool = loadColormap("cool");
  t.scene.functional.negativeColormap = &cool;
  t.scene.functional.threshold = 1;
  t.scene.functional.negativeThreshold = 1;
  t.scene.functional.maxMagnitude = 2;
  t.scene.functional.opacityScale = 0.3;
  RenderParams params;
  params.mode = RenderMode::Functional;
  // centredGrid is LAS: voxel i < 10 lies at world x > 0, on the image's left from anterior.
  const int y = kSize / 2, left = kSize / 2 - 8, right = kSize / 2 + 8;
  for (const auto& owner : bothRenderers()) {
    Renderer* r = owner.get();
    Frame f = test::renderWith(*r, t.scene, test::axisCamera(), params, kSize);
    const float* neg = f.pixel(left, y);  // red map: red; cool at 1: magenta (1, 0, 1)
    const float* pos = f.pixel(right, y);
    EXPECT_GT(neg[2], 0.3) << r->name() << ": negative in the cool map (blue)";
    EXPECT_GT(pos[0], 0.3) << r->name();
    EXPECT_LT(pos[2], 0.01) << r->name() << ": positive in the red map (no blue)";
    t.scene.functional.negativeThreshold = INFINITY;  // hide the negative sign
    f = test::renderWith(*r, t.scene, test::axisCamera(), params, kSize);
    EXPECT_EQ(f.pixel(left, y)[3], 0) << r->name();
    EXPECT_GT(f.pixel(right, y)[3], 0.3) << r->name();
    t.scene.functional.negativeThreshold = 1;
  }
}

}  // namespace
}  // namespace boldray

namespace boldray {
namespace {

/// Shading scales a sample's colour by shadeFactor(cos): a ramp along the view axis faces the
/// eye (factor ≈ 1.3), one across it is edge-on (0.3), and opacity is untouched.
TEST(Shading, FactorFollowsTheGradientAgainstTheView) {
  for (int axis : {0, 1}) {  // voxel axis i is world x (across the view), j is y (along it)
    test::TestScene t;
    t.anatomy = test::makeVolume(test::centredGrid(21), [&](double i, double j, double) {
      return 1.0 + 0.05 * (axis == 0 ? i : j);
    });
    t.link();
    t.scene.anatomy.window = {0.5, 2.5};
    t.scene.anatomy.opacityScale = 0.05;
    // Interior samples see the exact gradient, 0.05 per voxel (and 1 mm voxels): c = g/√(g²+ε²).
    const double g = 0.05, epsilon = Shading::kFlatFraction * 2.0;
    const double expected = axis == 0 ? shadeFactor(0) : shadeFactor(g / std::hypot(g, epsilon));
    const Vec3 inside{2.5, 1.5, -3};
    // (voxels are floats: 0.05 steps are stored to ~1e-8)
    EXPECT_NEAR(cpu::shadingAt(t.scene.anatomy, inside, {0, -1, 0}), expected, 1e-6);
    double centre[2][3];
    for (const auto& owner : bothRenderers()) {
      Renderer* r = owner.get();
      RenderParams params;
      t.scene.anatomy.shading = false;
      const Frame plain = test::renderWith(*r, t.scene, test::axisCamera(), params, kSize);
      t.scene.anatomy.shading = true;
      const Frame shaded = test::renderWith(*r, t.scene, test::axisCamera(), params, kSize);
      const float* a = plain.pixel(kSize / 2, kSize / 2);
      const float* b = shaded.pixel(kSize / 2, kSize / 2);
      EXPECT_EQ(a[3], b[3]) << r->name();
      for (int c = 0; c < 3; ++c) {
        // Edge-on: every sample, the faces' too, is exactly ambient. Facing: the first and last
        // samples see half the gradient (the lattice is clamped), the rest the exact one.
        EXPECT_NEAR(b[c] / a[c], expected, axis == 0 ? 1e-5 : 0.01) << r->name();
        centre[r->name() == "fast"][c] = b[c];
      }
    }
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(centre[0][c], centre[1][c], 1e-4);
  }
}

// Every 8-bit conversion (PNG, movie, canvas) rounds as std::lround of the clamped channel,
// up to the last bit, at each rounding boundary and for values outside [0, 1] and NaN.
TEST(Frame, EightBitChannelsAreTheClampedValueRoundedHalfAwayFromZero) {
  std::vector<float> values = {
      0.0f, -0.0f, 1.0f, -1.0f, 2.0f, 1e30f, -1e30f, std::numeric_limits<float>::infinity(),
      -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
      std::numeric_limits<float>::denorm_min(),
      // ·255 is the float just below ½, which x + 0.5f rounds up to 1.
      0x1.0101p-9f};
  for (int k = 0; k < 256; ++k) {
    // Around the value whose ·255 is k + ½ (and k itself), 40 floats either side.
    for (const float centre : {(k + 0.5f) / 255.0f, k / 255.0f}) {
      float below = centre, above = centre;
      for (int i = 0; i < 40; ++i) {
        below = std::nextafter(below, -1.0f), above = std::nextafter(above, 2.0f);
        values.push_back(below), values.push_back(above);
      }
      values.push_back(centre);
    }
  }
  std::mt19937 random(7);
  std::uniform_real_distribution<float> any(-0.25f, 1.25f);
  for (int i = 0; i < 100000; ++i) values.push_back(any(random));
  const int n = static_cast<int>((values.size() + 3) / 4);
  Frame frame(n, 1);
  std::copy(values.begin(), values.end(), frame.rgba.begin());
  const io::Rgb8Image rgb = toRgb8(frame);
  std::vector<std::uint8_t> rgba;
  toOpaqueRgba8(frame, rgba);
  for (std::size_t i = 0; i < frame.rgba.size(); ++i) {
    const float v = frame.rgba[i];
    const long expected = std::isnan(v) ? 0 : std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f);
    const std::size_t pixel = i / 4, c = i % 4;
    if (c == 3) {
      ASSERT_EQ(rgba[i], 255) << "pixel " << pixel;
      continue;
    }
    ASSERT_EQ(rgba[i], expected) << "value " << v << " (index " << i << ")";
    ASSERT_EQ(rgb.rgb[pixel * 3 + c], expected) << "value " << v << " (index " << i << ")";
  }  // The same values as rows of a frame, converted in bands of rows: the same bytes.
  Frame rows(16, (n + 15) / 16);
  std::copy(values.begin(), values.end(), rows.rgba.begin());
  std::vector<std::uint8_t> whole, banded(rows.rgba.size(), 0);
  toOpaqueRgba8(rows, whole);
  for (int y = 0; y < rows.height; y += 7)
    toOpaqueRgba8Rows(rows, y, std::min(y + 7, rows.height), banded.data());
  EXPECT_EQ(banded, whole);
  EXPECT_TRUE(std::equal(rgba.begin(), rgba.end(), whole.begin()));
}

}  // namespace
}  // namespace boldray
