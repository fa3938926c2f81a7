#pragma once
// Analytic scenes for the render tests: a cube of constant value centred on the world origin,
// seen straight down the y axis, so the central ray crosses exactly `n` one-millimetre samples.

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

}  // namespace boldray::test
