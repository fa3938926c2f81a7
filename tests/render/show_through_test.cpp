// Show-through: activation under an opaque, shaded anatomy is seen, its depth legible as how
// veiled it looks, and every ray that meets no activity draws as without it, bit for bit — in the
// reference and the fast renderer (the GPU's parity: gpu_vs_reference_test.cpp).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

constexpr double kRadiusMm = 40;                // the anatomy: an opaque ball
constexpr double kShallowMm = 5, kDeepMm = 25;  // blob centres below its surface (+y side)

/// An opaque ball of tissue (1 mm voxels, shaded) with two activity blobs on a 3 mm grid, one
/// 5 mm and one 25 mm below the surface the axis camera looks at.
test::TestScene buriedBlobs() {
  test::TestScene t;
  t.anatomy = test::makeVolume(test::centredGrid(96), [](double i, double j, double k) {
    const double x = i - 47.5, y = j - 47.5, z = k - 47.5;
    return std::sqrt(x * x + y * y + z * z) < kRadiusMm ? 100.0 : 0.0;
  });
  const Grid funcGrid = test::centredGrid(32, 3.0);
  t.baseline = test::makeVolume(funcGrid, [](double, double, double) { return 500.0; });
  t.current = test::makeVolume(funcGrid, [&](double i, double j, double k) {
    const Vec3 p = funcGrid.worldFromVoxel.transformPoint({i, j, k});
    auto blob = [&](double x, double y) {
      const double d2 = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y) + p.z * p.z;
      return 5 * std::exp(-d2 / (2 * 3.0 * 3.0));
    };
    return 500 + blob(-15, kRadiusMm - kShallowMm) + blob(15, kRadiusMm - kDeepMm);
  });
  t.link();
  t.scene.anatomy.window = {50, 150};
  t.scene.anatomy.opacityScale = 0.3;
  t.scene.anatomy.shading = true;
  t.scene.functional.threshold = 1.5;
  t.scene.functional.maxMagnitude = 5;
  t.scene.functional.opacityScale = 0.6;
  return t;
}

OrbitCamera fromAbove() {
  OrbitCamera c = test::axisCamera();  // along −y
  c.distanceMm = 260;
  return c;
}

constexpr int kFrameSize = 97;

struct Shown {
  double share = 0;              ///< of the activation MIP's lit pixels, those that show it
  double shallow = 0, deep = 0;  ///< mean |Δ| from the anatomy alone over each blob's pixels
  int lit = 0;
};

/// How the activation shows in `picture`, against the anatomy alone and the activity's MIP.
Shown measure(const Frame& picture, const Frame& anatomy, const Frame& mip) {
  Shown s;
  int shallow = 0, deep = 0;
  for (int y = 0; y < kFrameSize; ++y)
    for (int x = 0; x < kFrameSize; ++x) {
      if (mip.pixel(x, y)[3] < 0.05f) continue;
      double d = 0;
      for (int c = 0; c < 3; ++c)
        d = std::max(d, double(std::abs(picture.pixel(x, y)[c] - anatomy.pixel(x, y)[c])));
      ++s.lit;
      s.share += d >= 0.1;
      // The shallow blob is at world x −15, the deep at +15: left and right of the image's
      // centre as the camera sees them (its right is world −x from +y).
      (x > kFrameSize / 2 ? shallow : deep) += 1;
      (x > kFrameSize / 2 ? s.shallow : s.deep) += d;
    }
  s.share /= std::max(s.lit, 1);
  s.shallow /= std::max(shallow, 1);
  s.deep /= std::max(deep, 1);
  return s;
}

/// Every pixel where `guide` (the activity's own picture) is empty draws in `shown` as in
/// `hidden`, bit for bit; and such pixels are most of the frame.
void expectUnchangedWhereNothingShows(const Frame& shown, const Frame& hidden, const Frame& guide) {
  int untouched = 0;
  for (int y = 0; y < kFrameSize; ++y)
    for (int x = 0; x < kFrameSize; ++x) {
      if (guide.pixel(x, y)[3] != 0) continue;
      ++untouched;
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(shown.pixel(x, y)[c], hidden.pixel(x, y)[c]) << x << "," << y;
    }
  EXPECT_GT(untouched, kFrameSize * kFrameSize / 2);
}

/// The fast renderer's parity bounds against the reference (fast_vs_reference_test.cpp): every
/// colour channel within 2/255, their mean within 0.25/255.
void expectFastParity(const Frame& reference, const Frame& fast, const std::string& what) {
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < reference.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = std::abs(reference.rgba[i] - fast.rgba[i]);
    worst = std::max(worst, d);
    sum += d;
  }
  EXPECT_LE(worst * 255, 2.0) << what;
  EXPECT_LE(sum / (reference.rgba.size() * 0.75) * 255, 0.25) << what;
}

TEST(ShowThrough, BuriedActivationShowsWithItsDepthAndNothingElseChanges) {
  test::TestScene t = buriedBlobs();
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  RenderParams combined;
  combined.mode = RenderMode::Combined;
  RenderParams structural = combined;
  structural.mode = RenderMode::Structural;
  RenderParams functional = combined;
  functional.mode = RenderMode::Functional;
  for (Renderer* r : std::initializer_list<Renderer*>{&reference, &fast}) {
    SCOPED_TRACE(std::string(r->name()));
    const Frame anatomy = test::renderWith(*r, t.scene, fromAbove(), structural, kFrameSize);
    t.scene.functional.projection = Projection::Maximum;
    const Frame mip = test::renderWith(*r, t.scene, fromAbove(), functional, kFrameSize);
    t.scene.functional.projection = Projection::Composite;
    t.scene.showThroughMm = 0;
    const Frame hidden = test::renderWith(*r, t.scene, fromAbove(), combined, kFrameSize);
    t.scene.showThroughMm = 40;
    const Frame shown = test::renderWith(*r, t.scene, fromAbove(), combined, kFrameSize);
    const Shown before = measure(hidden, anatomy, mip), after = measure(shown, anatomy, mip);
    std::printf(
        "[show-through] %s: share %.3f -> %.3f (%d MIP pixels); |delta| shallow %.3f, "
        "deep %.3f\n",
        std::string(r->name()).c_str(), before.share, after.share, after.lit, after.shallow,
        after.deep);
    EXPECT_GT(after.lit, 60);
    EXPECT_LT(before.share, 0.5) << "the opaque ball must hide the deep blob";
    EXPECT_GE(after.share, 0.9);
    // Depth reads as the veil: the shallow blob stands out more than the deep one.
    EXPECT_GT(after.shallow, 1.3 * after.deep);
    EXPECT_GT(after.deep, 0.1);
    // A ray that meets no activity (the MIP's alpha 0) draws as without show-through, bit for
    // bit.
    expectUnchangedWhereNothingShows(shown, hidden, mip);
  }
}

/// The blobs of buriedBlobs as a map layer (their activity values on the run's grid), over the
/// anatomy alone: no run.
struct BuriedMap {
  test::TestScene t = buriedBlobs();
  Volume map;
  Colormap hot = loadColormap("hot");
  BuriedMap() {
    map.grid = t.current.grid;
    map.voxels.resize(t.current.voxels.size());
    for (std::size_t i = 0; i < map.voxels.size(); ++i)
      map.voxels[i] = t.current.voxels[i] - t.baseline.voxels[i];
    OverlayLayer layer;
    layer.map = t.scene.functional;
    layer.map.current = layer.map.baseline = layer.map.difference = &map;
    layer.map.colormap = &hot;
    layer.map.negativeColormap = nullptr;
    t.scene.overlays = {layer};
    t.scene.functional.current = t.scene.functional.baseline = nullptr;
  }
};

TEST(ShowThrough, AMapLayersActivationShowsThroughAsTheRunsDoes) {
  // A z map given as a layer (`--overlay zstat.nii.gz`) over an anatomy with no run: show-through
  // looks for its activity as for the run's, in both renderers, and only map layers count.
  BuriedMap b;
  test::TestScene& t = b.t;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  RenderParams structural;
  structural.mode = RenderMode::Structural;
  Scene bare = t.scene;
  bare.overlays.clear();
  Frame previous(1, 1);
  for (Renderer* r : std::initializer_list<Renderer*>{&reference, &fast}) {
    SCOPED_TRACE(std::string(r->name()));
    const Frame anatomy = test::renderWith(*r, bare, fromAbove(), structural, kFrameSize);
    // The layer's own picture (no anatomy drawn): where its activity lies along a ray.
    Scene layerOnly = t.scene;
    layerOnly.anatomy.opacityScale = 0;
    const Frame layer = test::renderWith(*r, layerOnly, fromAbove(), structural, kFrameSize);
    t.scene.showThroughMm = 0;
    const Frame hidden = test::renderWith(*r, t.scene, fromAbove(), structural, kFrameSize);
    t.scene.showThroughMm = 40;
    const Frame shown = test::renderWith(*r, t.scene, fromAbove(), structural, kFrameSize);
    const Shown before = measure(hidden, anatomy, layer), after = measure(shown, anatomy, layer);
    std::printf(
        "[show-through, map layer] %s: share %.3f -> %.3f (%d pixels); |delta| shallow %.3f -> "
        "%.3f, deep %.3f -> %.3f\n",
        std::string(r->name()).c_str(), before.share, after.share, after.lit, before.shallow,
        after.shallow, before.deep, after.deep);
    EXPECT_GT(after.lit, 60);
    EXPECT_GE(after.share, 0.9);
    // The opaque ball hid the deep blob; show-through is what shows it.
    EXPECT_LT(before.deep, 0.05);
    EXPECT_GT(after.deep, 0.1);
    // Depth reads as the veil here too, if less than with the run (0.43 against 0.34 here; the
    // run's 0.28 against 0.15): a layer is drawn over the tissue at its samples, not added to it.
    EXPECT_GT(after.shallow, 1.15 * after.deep);
    expectUnchangedWhereNothingShows(shown, hidden, layer);
    if (r == &fast) expectFastParity(previous, shown, "a map layer's show-through");
    previous = shown;
  }
  // A label layer is not activation: with only labels, show-through changes nothing.
  Volume labels = b.map;
  for (float& v : labels.voxels) v = v > 1.5f ? 1.0f : 0.0f;
  std::vector<Rgb> colours = {{}, {0.2f, 0.9f, 0.2f}};
  OverlayLayer region;
  region.labels = &labels;
  region.labelColours = &colours;
  region.labelOpacity = 0.5;
  t.scene.overlays = {region};
  t.scene.showThroughMm = 40;
  const Frame with = test::renderWith(reference, t.scene, fromAbove(), structural, kFrameSize);
  t.scene.showThroughMm = 0;
  const Frame without = test::renderWith(reference, t.scene, fromAbove(), structural, kFrameSize);
  EXPECT_EQ(with.rgba, without.rgba);
}

TEST(ShowThrough, TheFastRendererDrawsTheReferencesPicture) {
  test::TestScene t = buriedBlobs();
  t.scene.showThroughMm = 40;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (double step : {1.0, 2.0})
    for (double azimuth : {0.0, 35.0}) {
      RenderParams p;
      p.mode = RenderMode::Combined;
      p.stepVoxels = step;
      OrbitCamera camera = fromAbove();
      camera.azimuthDeg = azimuth;
      camera.elevationDeg = azimuth / 2;
      const Frame a = test::renderWith(reference, t.scene, camera, p, kFrameSize);
      const Frame b = test::renderWith(fast, t.scene, camera, p, kFrameSize);
      expectFastParity(a, b,
                       "step " + std::to_string(step) + " azimuth " + std::to_string(azimuth));
    }
}

}  // namespace
}  // namespace boldray
