// A picture's furniture (figure/furniture.h): the colour bar's pixels are the map at their
// value, the threshold's tick sits at the threshold, the scale bar spans its millimetres at the
// orbit centre's depth (checked with the camera's own rays), and each edge names its direction.

#include "boldray/figure/furniture.h"

#include <gtest/gtest.h>

#include <cmath>

#include "boldray/appearance/colormap.h"

namespace boldray::figure {
namespace {

io::Rgb8Image blackImage(int width, int height) {
  io::Rgb8Image image;
  image.width = width, image.height = height;
  image.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0);
  return image;
}

std::array<int, 3> pixelAt(const io::Rgb8Image& image, int x, int y) {
  const std::uint8_t* p = image.rgb.data() + (static_cast<std::size_t>(y) * image.width + x) * 3;
  return {p[0], p[1], p[2]};
}

std::array<int, 3> bytesOf(const Rgb& c) {
  auto byte = [](float v) { return static_cast<int>(std::lround(v * 255)); };
  return {byte(c.r), byte(c.g), byte(c.b)};
}

OrbitCamera someCamera() {
  OrbitCamera camera = OrbitCamera::fitting(Vec3{4, -10, 12}, 90, 1.5);
  camera.azimuthDeg = 30, camera.elevationDeg = 20, camera.zoom = 1.7;
  camera.panRightMm = 12, camera.panUpMm = -5;
  return camera;
}

TEST(Furniture, TheColourBarShowsTheMapAtEachRowsValueAndGreyBelowTheThresholds) {
  const Colormap positive = loadColormap("viridis"), negative = loadColormap("cool");
  ColourBar bar{"z", &positive, &negative, 8.0, 3.0, 4.0, true};
  io::Rgb8Image image = blackImage(384, 256);
  const OrbitCamera camera = someCamera();
  const FurnitureLayout layout =
      drawFurniture(image, Furniture{{bar}, false, 0, Rgb{}, "", "", "", 0}, camera,
                    cameraFrame(camera, 384, 256));
  ASSERT_EQ(layout.bars.size(), 1u);
  const FurnitureLayout::Bar& b = layout.bars[0];
  EXPECT_EQ(b.top, 8.0);  // both signs show: ±max
  EXPECT_EQ(b.bottom, -8.0);
  ASSERT_GT(b.height, 50);
  ASSERT_GT(b.width, 4);
  int shown = 0, grey = 0;
  for (int y = b.y; y < b.y + b.height; ++y) {
    const double value = b.top + (b.bottom - b.top) * (y + 0.5 - b.y) / b.height;
    std::array<int, 3> expected{128, 128, 128};
    if (value >= 3)
      expected = bytesOf(positive.lookup(value / 8)), ++shown;
    else if (value <= -4)
      expected = bytesOf(negative.lookup(-value / 8)), ++shown;
    else
      ++grey;
    for (int x : {b.x, b.x + b.width / 2, b.x + b.width - 1})
      ASSERT_EQ(pixelAt(image, x, y), expected) << "row " << y << " value " << value;
  }
  // (8 − 3) + (8 − 4) of 16 show; 7 of 16 are grey.
  EXPECT_NEAR(shown, b.height * 9.0 / 16, 2);
  EXPECT_NEAR(grey, b.height * 7.0 / 16, 2);
  // The ends are the maps' ends.
  EXPECT_EQ(pixelAt(image, b.x + 1, b.y), bytesOf(positive.lookup(1 - 1.0 / b.height)));
}

TEST(Furniture, EachThresholdHasATickAtItsValue) {
  const Colormap positive = loadColormap("hot"), negative = loadColormap("winter");
  ColourBar bar{"t", &positive, &negative, 10.0, 3.1, 6.0, true};
  io::Rgb8Image image = blackImage(512, 512);
  const OrbitCamera camera = someCamera();
  const FurnitureLayout layout =
      drawFurniture(image, Furniture{{bar}, false, 0, Rgb{}, "", "", "", 0}, camera,
                    cameraFrame(camera, 512, 512));
  const FurnitureLayout::Bar& b = layout.bars.at(0);
  ASSERT_EQ(b.tickRows.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const double value = i == 0 ? 3.1 : -6.0;
    const double row = b.y + (b.top - value) / (b.top - b.bottom) * b.height;
    EXPECT_NEAR(b.tickRows[i], row, 1.0) << value;
    // The tick: ink just right of the strip on its row, none two rows away.
    const int x = b.x + b.width + 2;
    EXPECT_EQ(pixelAt(image, x, b.tickRows[i]), (std::array<int, 3>{255, 255, 255})) << value;
    EXPECT_EQ(pixelAt(image, x, b.tickRows[i] + 3), (std::array<int, 3>{0, 0, 0})) << value;
    // The strip changes there: grey on the near side of the threshold, colour beyond.
    const int beyond = i == 0 ? b.tickRows[i] - 2 : b.tickRows[i] + 2;
    const int before = i == 0 ? b.tickRows[i] + 2 : b.tickRows[i] - 2;
    EXPECT_EQ(pixelAt(image, b.x + 2, before), (std::array<int, 3>{128, 128, 128})) << value;
    EXPECT_NE(pixelAt(image, b.x + 2, beyond), (std::array<int, 3>{128, 128, 128})) << value;
  }
  // One map over |value|: the bar runs from 0 to the maximum, one tick.
  ColourBar magnitude{"|x|", &positive, nullptr, 10.0, 3.1, 3.1, true};
  io::Rgb8Image second = blackImage(512, 512);
  const FurnitureLayout one =
      drawFurniture(second, Furniture{{magnitude}, false, 0, Rgb{}, "", "", "", 0}, camera,
                    cameraFrame(camera, 512, 512));
  EXPECT_EQ(one.bars.at(0).bottom, 0.0);
  EXPECT_EQ(one.bars.at(0).tickRows.size(), 1u);
}

TEST(Furniture, TheScaleBarSpansItsMillimetresAtTheOrbitCentresDepth) {
  const OrbitCamera camera = someCamera();
  const CameraFrame frame = cameraFrame(camera, 600, 400);
  io::Rgb8Image image = blackImage(600, 400);
  const FurnitureLayout layout =
      drawFurniture(image, Furniture{{}, false, 20, Rgb{}, "", "", "", 0}, camera, frame);
  ASSERT_GT(layout.scaleBarX1, layout.scaleBarX0 + 10);
  EXPECT_EQ(layout.scaleBarMm, 20);
  // The camera's rays through the bar's two ends, met with the plane through the (panned)
  // orbit centre facing the camera, lie 20 mm apart (to within the half pixel each end rounds).
  const Vec3 centre =
      camera.targetWorld + frame.rightWorld * camera.panRightMm + frame.upWorld * camera.panUpMm;
  auto onPlane = [&](double x) {
    const Ray ray = frame.rayThroughPixel(x, layout.scaleBarY + 0.5);
    const double t = dot(centre - ray.originWorld, frame.forwardWorld) /
                     dot(ray.directionWorld, frame.forwardWorld);
    return ray.originWorld + ray.directionWorld * t;
  };
  const double mm = length(onPlane(layout.scaleBarX1) - onPlane(layout.scaleBarX0));
  EXPECT_NEAR(mm, 20, millimetresPerPixel(camera, frame));
  // Drawn there: ink along the bar, none past its end.
  const int y = layout.scaleBarY + 1;
  EXPECT_EQ(pixelAt(image, layout.scaleBarX0 + 1, y), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(pixelAt(image, layout.scaleBarX1 - 1, y), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(pixelAt(image, layout.scaleBarX1 + 2, y), (std::array<int, 3>{0, 0, 0}));
  // Zoomed in twice as far, the same millimetres take twice the pixels.
  OrbitCamera closer = camera;
  closer.zoom *= 2;
  io::Rgb8Image again = blackImage(600, 400);
  const FurnitureLayout zoomed = drawFurniture(
      again, Furniture{{}, false, 20, Rgb{}, "", "", "", 0}, closer, cameraFrame(closer, 600, 400));
  EXPECT_NEAR(zoomed.scaleBarX1 - zoomed.scaleBarX0, 2 * (layout.scaleBarX1 - layout.scaleBarX0),
              1);
  // A round length when none is given: 1, 2 or 5 × 10^k mm, at most a fifth of the width.
  const FurnitureLayout automatic =
      drawFurniture(again, Furniture{{}, false, -1, Rgb{}, "", "", "", 0}, camera, frame);
  const double mantissa =
      automatic.scaleBarMm / std::pow(10.0, std::floor(std::log10(automatic.scaleBarMm)));
  EXPECT_TRUE(mantissa == 1 || mantissa == 2 || mantissa == 5) << automatic.scaleBarMm;
  EXPECT_LE(automatic.scaleBarX1 - automatic.scaleBarX0, 600 / 5 + 1);
  EXPECT_GT(automatic.scaleBarX1 - automatic.scaleBarX0, 600 / 5 / 2.5 - 1);
}

TEST(Furniture, EachEdgeNamesItsAnatomicalDirection) {
  EXPECT_EQ(directionLetters({1, 0, 0}), "R");
  EXPECT_EQ(directionLetters({-1, 0, 0}), "L");
  EXPECT_EQ(directionLetters({0, 1, 0}), "A");
  EXPECT_EQ(directionLetters({0, -0.2, -1}), "I");
  EXPECT_EQ(directionLetters({-0.7, 0.6, 0}), "LA");  // 40° from L towards A
  EXPECT_EQ(directionLetters({0.2, 0, 1}), "S");      // 11°: one letter
  auto labels = [](double azimuth, double elevation) {
    OrbitCamera camera = OrbitCamera::fitting(Vec3{0, 0, 0}, 80, 1);
    camera.azimuthDeg = azimuth, camera.elevationDeg = elevation;
    io::Rgb8Image image = blackImage(256, 256);
    const FurnitureLayout layout = drawFurniture(
        image, Furniture{{}, true, 0, Rgb{}, "", "", "", 0}, camera, cameraFrame(camera, 256, 256));
    std::vector<std::string> texts;
    for (const auto& label : layout.edgeLabels) texts.push_back(label.text);
    return texts;  // left, right, top, bottom
  };
  // From the front (anterior), the patient's right is on the picture's left (as camera.h says).
  EXPECT_EQ(labels(0, 0), (std::vector<std::string>{"R", "L", "S", "I"}));
  // From the right: anterior to the right of the picture.
  EXPECT_EQ(labels(90, 0), (std::vector<std::string>{"P", "A", "S", "I"}));
  // From above (tipped over from the front): posterior at the top.
  EXPECT_EQ(labels(0, 89.9), (std::vector<std::string>{"R", "L", "P", "A"}));
  EXPECT_EQ(labels(180, 0), (std::vector<std::string>{"L", "R", "S", "I"}));
}

}  // namespace
}  // namespace boldray::figure
