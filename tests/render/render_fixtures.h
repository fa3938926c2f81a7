#pragma once
// Analytic scenes for the render tests: a cube of constant value centred on the world origin,
// seen straight down the y axis, so the central ray crosses exactly `n` one-millimetre samples.

#include <cmath>
#include <vector>

#include "boldray/render/framing.h"
#include "boldray/render/renderer.h"
#include "support/test_support.h"

namespace boldray::test {

/// A grid of n³ 1 mm voxels, LAS like real data, whose box is centred on the world origin.
inline Grid centredGrid(std::int64_t n, double spacing = 1.0) {
  Mat4 worldFromVoxel = Mat4::identity();
  worldFromVoxel.m[0][0] = -spacing;
  worldFromVoxel.m[1][1] = spacing;
  worldFromVoxel.m[2][2] = spacing;
  const double half = (static_cast<double>(n) - 1) / 2 * spacing;
  worldFromVoxel.m[0][3] = half;
  worldFromVoxel.m[1][3] = -half;
  worldFromVoxel.m[2][3] = -half;
  return Grid::make({n, n, n}, worldFromVoxel);
}

/// Owns what a Scene points to.
struct TestScene {
  Volume anatomy, current, baseline;
  OpacityTable opacity;
  Colormap gray = loadColormap("gray");
  Colormap red = loadColormap("red");
  Scene scene;

  void link() {
    scene.anatomy.volume = &anatomy;
    scene.anatomy.opacity = &opacity;
    scene.anatomy.colormap = &gray;
    scene.functional.current = &current;
    scene.functional.baseline = &baseline;
    scene.functional.colormap = &red;
  }
};

/// Looks along −y at the origin from 100 mm; odd image sizes put a pixel centre on the axis.
inline OrbitCamera axisCamera() {
  OrbitCamera c;
  c.targetWorld = {0, 0, 0};
  c.distanceMm = 100;
  return c;
}

inline Frame renderWith(Renderer& r, const Scene& s, const OrbitCamera& c, const RenderParams& p,
                        int size = 33) {
  Frame f(size, size);
  r.renderScene(s, c, p, f);
  return f;
}

/// The golden scenes' phantom: a shell (cortex-like) around a dimmer core, with a notch so views
/// differ, and two activity blobs of opposite sign on a coarse, differently placed grid.
inline TestScene phantomScene() {
  TestScene t;
  // Anatomy: a shell (cortex-like) around a dimmer core, with a notch so views differ.
  t.anatomy = makeVolume(centredGrid(48), [](double i, double j, double k) {
    const double x = i - 23.5, y = j - 23.5, z = k - 23.5;
    const double r = std::sqrt(x * x + y * y + z * z);
    if (r > 21 || (x > 6 && z > 6)) return 0.0;
    return r > 15 ? 140.0 + 2.0 * z : 60.0 + r;
  });
  // Activity: two blobs of opposite sign on a coarse, differently placed grid.
  const Grid funcGrid = centredGrid(12, 4.0);
  t.baseline = makeVolume(funcGrid, [](double, double, double) { return 800.0; });
  t.current = makeVolume(funcGrid, [](double i, double j, double k) {
    auto blob = [&](double ci, double cj, double ck) {
      const double d2 = (i - ci) * (i - ci) + (j - cj) * (j - cj) + (k - ck) * (k - ck);
      return std::exp(-d2 / 2.0);
    };
    return 800.0 + 60 * blob(3, 5, 7) - 40 * blob(8, 6, 4);
  });
  t.link();
  t.scene.anatomy.window = {50, 200};
  t.scene.anatomy.opacityScale = 0.15;
  t.scene.functional.threshold = 8;
  t.scene.functional.maxMagnitude = 50;
  t.scene.functional.opacityScale = 0.6;
  return t;
}

/// The golden scenes' camera: the default framing (the sphere around what the window shows,
/// render/framing.h), turned to azimuth 30 and elevation 20.
inline OrbitCamera phantomCamera(const TestScene& t) {
  const SphereWorld framed = visibleSphereWorld(
      t.anatomy.grid, buildMacrocellGrid(t.anatomy, kAnatomyCellVoxels), t.scene.anatomy.window);
  OrbitCamera cam = OrbitCamera::fitting(framed.centreWorld, framed.radiusMm, 1.0);
  cam.azimuthDeg = 30;
  cam.elevationDeg = 20;
  return cam;
}

/// Two overlays on the synth dataset, each on its own grid: a signed map (two blobs, 3 mm voxels,
/// stored RAS and turned 20° about z) and a label image's outline (2 mm, LAS, shifted).
struct OverlayFixture {
  Volume map, labels;
  Colormap viridis = loadColormap("viridis"), cool = loadColormap("cool");
  std::vector<Rgb> colours = {{}, {0.9f, 0.2f, 0.1f}, {0.1f, 0.8f, 0.3f}};
  std::vector<OverlayLayer> layers;

  explicit OverlayFixture(const Grid& anatomy) {
    const Vec3 centre = anatomy.worldFromVoxel.transformPoint(
        {(anatomy.dims[0] - 1) / 2.0, (anatomy.dims[1] - 1) / 2.0, (anatomy.dims[2] - 1) / 2.0});
    Mat4 turned = Mat4::identity();
    const double c = std::cos(0.35), s = std::sin(0.35);
    turned.m[0][0] = 3 * c, turned.m[0][1] = -3 * s, turned.m[1][0] = 3 * s, turned.m[1][1] = 3 * c;
    turned.m[2][2] = 3;
    for (int a = 0; a < 3; ++a) turned.m[a][3] = centre[a] - 30;
    map = test::makeVolume(Grid::make({20, 20, 20}, turned), [](double i, double j, double k) {
      const auto blob = [&](double ci, double cj, double ck, double r) {
        return std::exp(-((i - ci) * (i - ci) + (j - cj) * (j - cj) + (k - ck) * (k - ck)) / r);
      };
      return 7 * blob(8, 9, 11, 6) - 5 * blob(13, 6, 7, 4);
    });
    Mat4 las = Mat4::identity();
    las.m[0][0] = -2, las.m[1][1] = 2, las.m[2][2] = 2;
    las.m[0][3] = centre[0] + 25, las.m[1][3] = centre[1] - 20, las.m[2][3] = centre[2] - 15;
    labels = test::makeVolume(Grid::make({25, 22, 16}, las), [](double i, double j, double k) {
      if ((i - 8) * (i - 8) + (j - 10) * (j - 10) + (k - 8) * (k - 8) < 30) return 1.0;
      return i > 14 && i < 21 && j > 4 && j < 18 && k > 3 ? 2.0 : 0.0;
    });
    OverlayLayer m;
    m.map.current = m.map.baseline = m.map.difference = &map;
    m.map.threshold = 2;
    m.map.negativeThreshold = 1.5;
    m.map.maxMagnitude = 7;
    m.map.opacityScale = 0.5;
    m.map.colormap = &viridis;
    m.map.negativeColormap = &cool;
    OverlayLayer l;
    l.labels = &labels;
    l.labelColours = &colours;
    l.labelOpacity = 0.4;
    layers = {m, l};
  }
};

}  // namespace boldray::test
