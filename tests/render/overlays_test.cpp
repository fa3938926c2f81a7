// Overlay layers: two overlapping slabs of known colour and opacity composite as the closed form
// of their blend, in every CPU backend; a layer stored RAS, LAS or with its axes permuted draws the
// same picture; labels show at the nearest voxel.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

constexpr int kCube = 20;  // the anatomy's cube, 1 mm voxels, centred on the origin

/// A grid of 1 mm voxels covering x, z like the anatomy and, along y, the voxel centres
/// yFirst … yFirst + ny − 1: the axis camera's central ray samples each at its centre.
Grid slabGrid(std::int64_t ny, double yFirst) {
  Mat4 worldFromVoxel = Mat4::identity();
  worldFromVoxel.m[0][0] = -1;
  worldFromVoxel.m[0][3] = (kCube - 1) / 2.0;
  worldFromVoxel.m[1][3] = yFirst;
  worldFromVoxel.m[2][3] = -(kCube - 1) / 2.0;
  return Grid::make({kCube, ny, kCube}, worldFromVoxel);
}

/// A map layer of constant `value` over `grid`, shown at full colour (value = maxMagnitude).
struct MapLayer {
  Volume volume;
  Colormap colormap;
  OverlayLayer layer;

  MapLayer(const Grid& grid, double value, const char* cmap, double opacity, LayerBlend blend)
      : volume(test::makeVolume(grid, [&](double, double, double) { return value; })),
        colormap(loadColormap(cmap)) {
    FunctionalLayer& f = layer.map;
    f.current = f.baseline = f.difference = &volume;
    f.threshold = 1;
    f.maxMagnitude = value;
    f.opacityScale = opacity;
    f.colormap = &colormap;
    layer.blend = blend;
  }
};

/// The anatomy is there but transparent (outside its window): only the overlays show.
test::TestScene invisibleAnatomy() {
  test::TestScene t;
  t.anatomy =
      test::makeVolume(test::centredGrid(kCube), [](double, double, double) { return 250.0; });
  t.link();
  t.scene.anatomy.window = {0, 200};
  return t;
}

struct Sample {
  double alpha;
  Rgb premultiplied;
};

/// Front-to-back compositing of samples (paper, eq. 1–2), written out.
std::array<double, 4> composited(const std::vector<Sample>& samples) {
  double r = 0, g = 0, b = 0, a = 0;
  for (const Sample& s : samples) {
    r += (1 - a) * s.premultiplied.r;
    g += (1 - a) * s.premultiplied.g;
    b += (1 - a) * s.premultiplied.b;
    a += (1 - a) * s.alpha;
  }
  return {r, g, b, a};
}

Sample alone(double alpha, Rgb c) {
  return {alpha, {float(alpha * c.r), float(alpha * c.g), float(alpha * c.b)}};
}

TEST(Overlays, TwoOverlappingSlabsCompositeAsTheClosedFormOfTheirBlend) {
  // The ray comes from +y. Slab A holds y = 5.5 … −1.5 (8 samples), slab B (on top) y = 1.5 …
  // −6.5 (9 samples): 4 samples of A alone, 4 of both, 5 of B alone.
  const double alphaA = 0.3, alphaB = 0.2;
  for (const LayerBlend blend : {LayerBlend::Over, LayerBlend::Add, LayerBlend::Max}) {
    SCOPED_TRACE(std::string(layerBlendName(blend)));
    test::TestScene t = invisibleAnatomy();
    MapLayer a(slabGrid(8, -1.5), 40, "red", alphaA, LayerBlend::Over);
    MapLayer b(slabGrid(9, -6.5), 25, "blue", alphaB, blend);
    t.scene.overlays = {a.layer, b.layer};
    const Rgb ca = a.colormap.lookup(1), cb = b.colormap.lookup(1);
    // Both, as the blend's closed form: B's sample over (or added to, or the larger of) A's.
    Sample both{};
    switch (blend) {
      case LayerBlend::Over:
        both.alpha = alphaB + (1 - alphaB) * alphaA;
        both.premultiplied = {float(alphaB * cb.r + (1 - alphaB) * alphaA * ca.r),
                              float(alphaB * cb.g + (1 - alphaB) * alphaA * ca.g),
                              float(alphaB * cb.b + (1 - alphaB) * alphaA * ca.b)};
        break;
      case LayerBlend::Add:
        both.alpha = alphaA + alphaB;
        both.premultiplied = {float(alphaA * ca.r + alphaB * cb.r),
                              float(alphaA * ca.g + alphaB * cb.g),
                              float(alphaA * ca.b + alphaB * cb.b)};
        break;
      case LayerBlend::Max:  // B is the less opaque: A's sample stays
        both = alone(alphaA, ca);
        break;
    }
    std::vector<Sample> samples(4, alone(alphaA, ca));
    samples.insert(samples.end(), 4, both);
    samples.insert(samples.end(), 5, alone(alphaB, cb));
    const auto expected = composited(samples);
    RenderParams p;
    p.terminateAt = 1;
    cpu::ReferenceRenderer reference;
    cpu::FastRenderer fast;
    for (Renderer* r : std::initializer_list<Renderer*>{&reference, &fast}) {
      SCOPED_TRACE(std::string(r->name()));
      const Frame f = test::renderWith(*r, t.scene, test::axisCamera(), p);
      const float* px = f.pixel(16, 16);
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(px[c], expected[c], 2e-6) << "channel " << c;
    }
  }
  // Max keeps the more opaque: with B the more opaque, B's sample wins where both are.
  test::TestScene t = invisibleAnatomy();
  MapLayer a(slabGrid(8, -1.5), 40, "red", 0.2, LayerBlend::Over);
  MapLayer b(slabGrid(9, -6.5), 25, "blue", 0.5, LayerBlend::Max);
  t.scene.overlays = {a.layer, b.layer};
  std::vector<Sample> samples(4, alone(0.2, a.colormap.lookup(1)));
  samples.insert(samples.end(), 9, alone(0.5, b.colormap.lookup(1)));
  const auto expected = composited(samples);
  RenderParams p;
  p.terminateAt = 1;
  cpu::ReferenceRenderer reference;
  const Frame frame = test::renderWith(reference, t.scene, test::axisCamera(), p);
  const float* px = frame.pixel(16, 16);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(px[c], expected[c], 2e-6) << "channel " << c;
}

TEST(Overlays, AnOverlayAddsNothingWhereItShowsNothing) {
  // A scene without overlays and the same scene with one below its threshold draw the same
  // pixels, bit for bit.
  test::TestScene t = test::phantomScene();
  const OrbitCamera camera = test::phantomCamera(t);
  RenderParams p;
  p.mode = RenderMode::Combined;
  cpu::ReferenceRenderer r;
  const Frame without = test::renderWith(r, t.scene, camera, p, 48);
  MapLayer hidden(test::centredGrid(30, 1.5), 2, "viridis", 0.6, LayerBlend::Over);
  hidden.layer.map.threshold = 3;
  t.scene.overlays = {hidden.layer};
  const Frame with = test::renderWith(r, t.scene, camera, p, 48);
  EXPECT_EQ(without.rgba, with.rgba);
}

/// A map over the world, `value(x, y, z)`, stored on a grid whose voxel (i, j, k) lies at
/// `worldFromVoxel`: the same field, whatever the storage order.
Volume storedAs(const Mat4& worldFromVoxel, std::array<std::int64_t, 3> dims,
                const std::function<double(Vec3)>& value) {
  const Grid grid = Grid::make(dims, worldFromVoxel);
  return test::makeVolume(grid, [&](double i, double j, double k) {
    return value(grid.worldFromVoxel.transformPoint({i, j, k}));
  });
}

TEST(Overlays, ALayerStoredRasLasOrPermutedDrawsTheSamePicture) {
  // A blob at (6, −3, 4) mm and a ridge along x, on a 2 mm lattice whose centres sit at the
  // same world points in all three storages.
  const auto field = [](Vec3 p) {
    const double d2 = (p[0] - 6) * (p[0] - 6) + (p[1] + 3) * (p[1] + 3) + (p[2] - 4) * (p[2] - 4);
    return 8 * std::exp(-d2 / 18) + 4 * std::exp(-(p[2] + 5) * (p[2] + 5) / 4) * (p[0] > 0);
  };
  constexpr std::int64_t n = 16;
  const double half = (n - 1) / 2.0 * 2;
  Mat4 ras = Mat4::identity();
  for (int a = 0; a < 3; ++a) ras.m[a][a] = 2, ras.m[a][3] = -half;
  Mat4 las = ras;
  las.m[0][0] = -2, las.m[0][3] = half;
  Mat4 permuted{};  // voxel axes (i, j, k) along world (z, x, −y)
  permuted.m[2][0] = 2, permuted.m[0][1] = 2, permuted.m[1][2] = -2;
  permuted.m[0][3] = -half, permuted.m[1][3] = half, permuted.m[2][3] = -half;
  permuted.m[3][3] = 1;
  test::TestScene t = test::phantomScene();
  const OrbitCamera camera = test::phantomCamera(t);
  RenderParams p;
  p.mode = RenderMode::Combined;
  cpu::ReferenceRenderer r;
  std::vector<Frame> frames;
  for (const Mat4& m : {ras, las, permuted}) {
    Volume v = storedAs(m, {n, n, n}, field);
    MapLayer layer(v.grid, 1, "viridis", 0.5, LayerBlend::Over);
    layer.volume = std::move(v);
    layer.layer.map.current = layer.layer.map.baseline = layer.layer.map.difference = &layer.volume;
    layer.layer.map.threshold = 2;
    layer.layer.map.maxMagnitude = 8;
    t.scene.overlays = {layer.layer};
    frames.push_back(test::renderWith(r, t.scene, camera, p, 48));
  }
  double shown = 0;
  for (std::size_t i = 0; i < frames[0].rgba.size(); ++i) {
    ASSERT_NEAR(frames[1].rgba[i], frames[0].rgba[i], 1e-5) << "LAS, value " << i;
    ASSERT_NEAR(frames[2].rgba[i], frames[0].rgba[i], 1e-5) << "permuted, value " << i;
    shown += frames[0].rgba[i];
  }
  t.scene.overlays.clear();
  double without = 0;
  for (const float v : test::renderWith(r, t.scene, camera, p, 48).rgba) without += v;
  EXPECT_GT(std::abs(shown - without), 1.0) << "the layer must show in the picture";
}

TEST(Overlays, LabelsShowTheirColourAtTheNearestVoxel) {
  // Labels 1 and 2 side by side along y; a sample 0.4 voxel from a label boundary takes the
  // nearer voxel's label, never a blend of the two indices.
  Volume labels = test::makeVolume(slabGrid(8, -1.5),
                                   [](double, double j, double) { return j < 4 ? 1.0 : 2.0; });
  EXPECT_EQ(labelIndexAt(labels, {3, 3.4, 3}), 1);
  EXPECT_EQ(labelIndexAt(labels, {3, 3.6, 3}), 2);
  EXPECT_EQ(labelIndexAt(labels, {3, 7.4, 3}), 2);
  EXPECT_EQ(labelIndexAt(labels, {3, 7.6, 3}), 0);  // past the lattice
  EXPECT_EQ(labelIndexAt(labels, {-0.6, 3, 3}), 0);
  const std::vector<Rgb> colours = {{}, {1, 0, 0}, {0, 1, 0}};
  test::TestScene t = invisibleAnatomy();
  OverlayLayer layer;
  layer.labels = &labels;
  layer.labelColours = &colours;
  layer.labelOpacity = 0.25;
  t.scene.overlays = {layer};
  RenderParams p;
  p.terminateAt = 1;
  // From +y: y = 5.5 … 2.5 are label 2 (j = 7 … 4), then 1.5 … −1.5 label 1.
  std::vector<Sample> samples(4, alone(0.25, colours[2]));
  samples.insert(samples.end(), 4, alone(0.25, colours[1]));
  const auto expected = composited(samples);
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (Renderer* r : std::initializer_list<Renderer*>{&reference, &fast}) {
    const Frame frame = test::renderWith(*r, t.scene, test::axisCamera(), p);
    const float* px = frame.pixel(16, 16);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(px[c], expected[c], 2e-6) << r->name() << " " << c;
  }
}

}  // namespace
}  // namespace boldray
