// Golden images where no formula exists: a phantom scene in each mode, compared per pixel.
// On failure the actual and diff images are written to the build folder. Expected images change
// only through scripts/update-golden-images.sh (BOLDRAY_UPDATE_GOLDEN=1).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/io/png.h"
#include "boldray/render/framing.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

/// Per-pixel tolerance: float rounding across compilers and CPUs, not rendering changes.
constexpr int kMaxChannelDifference = 2;     // of 255
constexpr double kMaxMeanDifference = 0.25;  // of 255

test::TestScene phantomScene() {
  test::TestScene t;
  // Anatomy: a shell (cortex-like) around a dimmer core, with a notch so views differ.
  t.anatomy = test::makeVolume(test::centredGrid(48), [](double i, double j, double k) {
    const double x = i - 23.5, y = j - 23.5, z = k - 23.5;
    const double r = std::sqrt(x * x + y * y + z * z);
    if (r > 21 || (x > 6 && z > 6)) return 0.0;
    return r > 15 ? 140.0 + 2.0 * z : 60.0 + r;
  });
  // Activity: two blobs of opposite sign on a coarse, differently placed grid.
  const Grid funcGrid = test::centredGrid(12, 4.0);
  t.baseline = test::makeVolume(funcGrid, [](double, double, double) { return 800.0; });
  t.current = test::makeVolume(funcGrid, [](double i, double j, double k) {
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

void checkGolden(const std::string& name, RenderMode mode) {
  test::TestScene t = phantomScene();
  // The default framing: the sphere around what the window shows (render/framing.h).
  const SphereWorld framed = visibleSphereWorld(
      t.anatomy.grid, buildMacrocellGrid(t.anatomy, kAnatomyCellVoxels), t.scene.anatomy.window);
  OrbitCamera cam = OrbitCamera::fitting(framed.centreWorld, framed.radiusMm, 1.0);
  cam.azimuthDeg = 30;
  cam.elevationDeg = 20;
  RenderParams p;
  p.mode = mode;
  p.background = {0.05f, 0.05f, 0.1f};
  cpu::ReferenceRenderer r;
  Frame frame(96, 96);
  r.renderScene(t.scene, cam, p, frame);
  const io::Rgb8Image actual = toRgb8(frame);

  const std::string expectedPath =
      std::string(BOLDRAY_TEST_SOURCE_DIR) + "/render/golden/" + name + ".png";
  if (const char* update = std::getenv("BOLDRAY_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    io::writePng(expectedPath, actual);
    GTEST_SKIP() << "updated " << expectedPath;
  }
  ASSERT_TRUE(std::filesystem::exists(expectedPath)) << expectedPath;
  const io::Rgb8Image expected = io::readPng(expectedPath);
  ASSERT_EQ(expected.width, actual.width);
  ASSERT_EQ(expected.height, actual.height);
  io::Rgb8Image diff = actual;
  int worst = 0;
  double sum = 0;
  for (std::size_t i = 0; i < actual.rgb.size(); ++i) {
    const int d = std::abs(int(actual.rgb[i]) - int(expected.rgb[i]));
    worst = std::max(worst, d);
    sum += d;
    diff.rgb[i] = static_cast<std::uint8_t>(std::min(255, d * 16));
  }
  const double mean = sum / static_cast<double>(actual.rgb.size());
  // The images must also show something: a blank render is never golden.
  int lit = 0;
  for (std::size_t i = 0; i < actual.rgb.size(); i += 3)
    lit += actual.rgb[i] > 40 || actual.rgb[i + 1] > 40;
  EXPECT_GT(lit, 300) << name << " is (nearly) blank";
  if (worst > kMaxChannelDifference || mean > kMaxMeanDifference) {
    const std::string outDir = std::string(BOLDRAY_TEST_BINARY_DIR) + "/golden_failures";
    std::filesystem::create_directories(outDir);
    io::writePng(outDir + "/" + name + "_actual.png", actual);
    io::writePng(outDir + "/" + name + "_diff.png", diff);
    ADD_FAILURE() << name << ": max channel difference " << worst << ", mean " << mean
                  << " (limits " << kMaxChannelDifference << ", " << kMaxMeanDifference
                  << "); actual and diff images in " << outDir;
  }
}

TEST(Golden, Structural) {
  checkGolden("structural", RenderMode::Structural);
}
TEST(Golden, Functional) {
  checkGolden("functional", RenderMode::Functional);
}
TEST(Golden, Combined) {
  checkGolden("combined", RenderMode::Combined);
}

}  // namespace
}  // namespace boldray
