// Golden images where no formula exists: a phantom scene in each mode, compared per pixel.
// On failure the actual and diff images are written to the build folder. Expected images change
// only through scripts/update-golden-images.sh (BOLDRAY_UPDATE_GOLDEN=1).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/io/png.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

/// Per-pixel tolerance: float rounding across compilers and CPUs, not rendering changes.
constexpr int kMaxChannelDifference = 2;     // of 255
constexpr double kMaxMeanDifference = 0.25;  // of 255

void checkGolden(const std::string& name, RenderMode mode) {
  test::TestScene t = test::phantomScene();
  const OrbitCamera cam = test::phantomCamera(t);
  RenderParams p;
  p.mode = mode;
  p.background = {0.05f, 0.05f, 0.1f};
  cpu::ReferenceRenderer r;
  Frame frame(96, 96);
  r.renderScene(t.scene, cam, p, frame);
  const io::Rgb8Image actual = toRgb8(frame);

  const std::string expectedPath = test::testSourceDir() + "/render/golden/" + name + ".png";
  if (const char* update = std::getenv("BOLDRAY_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    // CI compares with the images in the repo; it never makes them (an update there would
    // pass whatever the renderer draws).
    ASSERT_EQ(std::getenv("CI"), nullptr) << "BOLDRAY_UPDATE_GOLDEN is refused when CI is set";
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
    const std::string outDir = test::testBinaryDir() + "/golden_failures";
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
