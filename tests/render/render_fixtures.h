#pragma once
// Analytic scenes for the render tests: a cube of constant value centred on the world origin,
// seen straight down the y axis, so the central ray crosses exactly `n` one-millimetre samples.

#include <cmath>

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

}  // namespace boldray::test
