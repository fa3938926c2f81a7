// Classification inputs: the paper's Gaussian opacity, windows, opacity correction, colour maps
// loaded from data files, and the data-driven defaults.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <cmath>
#include <fstream>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/appearance/colormap.h"
#include "boldray/appearance/transfer_function.h"
#include "boldray/volume/statistics.h"
#include "support/test_support.h"

namespace boldray {
namespace {

TEST(OpacityTable, GaussianPeaksAtTheWindowCentreAndIsNearZeroAtItsEnds) {
  const OpacityTable table;
  EXPECT_NEAR(table.lookup(0.5), 1.0, 1e-6);
  EXPECT_NEAR(table.lookup(0.0), std::exp(-4.5), 1e-6);
  EXPECT_NEAR(table.lookup(1.0), std::exp(-4.5), 1e-6);
  // One σ (= 1/6 of the window) from the centre.
  EXPECT_NEAR(table.lookup(0.5 + 1.0 / 6.0), std::exp(-0.5), 1e-3);
  EXPECT_EQ(table.lookup(-0.01), 0.0);
  EXPECT_EQ(table.lookup(1.01), 0.0);
  EXPECT_EQ(table.lookup(std::nan("")), 0.0);
}

TEST(Window, ContainsAndNormalizes) {
  const Window w{100, 300};
  EXPECT_TRUE(w.contains(100));
  EXPECT_TRUE(w.contains(300));
  EXPECT_FALSE(w.contains(99.9));
  EXPECT_FALSE(w.contains(std::nan("")));
  EXPECT_DOUBLE_EQ(w.normalize(250), 0.75);
}

TEST(OpacityCorrection, MatchesTheFormulaAndComposesOverSteps) {
  EXPECT_DOUBLE_EQ(correctOpacity(0.3, 1.0), 0.3);
  EXPECT_NEAR(correctOpacity(0.3, 2.0), 1 - 0.7 * 0.7, 1e-12);
  EXPECT_NEAR(correctOpacity(0.3, 0.5), 1 - std::sqrt(0.7), 1e-12);
  // Two half steps transmit what one full step does.
  const double half = correctOpacity(0.3, 0.5);
  EXPECT_NEAR((1 - half) * (1 - half), 0.7, 1e-12);
}

TEST(Colormaps, EveryShippedMapLoadsWithSensibleEnds) {
  // Every file in data/colormaps, found by walking the folder: a new map is tested by adding it.
  std::vector<std::string> shipped;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(test::testSourceDir()) / ".." / "data" / "colormaps"))
    if (entry.path().extension() == ".json") shipped.push_back(entry.path().stem().string());
  ASSERT_GE(shipped.size(), 8u);
  const std::vector<std::string> available = availableColormaps();
  for (const std::string& name : shipped) {
    EXPECT_NE(std::find(available.begin(), available.end(), name), available.end()) << name;
    const Colormap map = loadColormap(name);
    EXPECT_EQ(map.name(), name);
    ASSERT_FALSE(map.table().empty()) << name;
    for (const Rgb& c : map.table()) {
      ASSERT_GE(std::min({c.r, c.g, c.b}), 0.0f) << name;
      ASSERT_LE(std::max({c.r, c.g, c.b}), 1.0f) << name;
    }
  }
  // The maps the project brief asks to ship.
  for (const char* name : {"gray", "blue", "red", "hot", "cool", "winter", "nih", "viridis"})
    EXPECT_NE(std::find(shipped.begin(), shipped.end(), name), shipped.end()) << name;
  const Colormap gray = loadColormap("gray");
  EXPECT_FLOAT_EQ(gray.lookup(0.0).r, 0.0f);
  EXPECT_FLOAT_EQ(gray.lookup(1.0).g, 1.0f);
  EXPECT_NEAR(gray.lookup(0.5).b, 0.5f, 1e-6);
  const Colormap red = loadColormap("red");  // the paper's "red × magnitude"
  EXPECT_NEAR(red.lookup(0.25).r, 0.25f, 1e-6);
  EXPECT_FLOAT_EQ(red.lookup(0.25).g, 0.0f);
  const Colormap hot = loadColormap("hot");
  EXPECT_FLOAT_EQ(hot.lookup(1.0).b, 1.0f);
  EXPECT_FLOAT_EQ(hot.lookup(0.0).r, 0.0f);
}

TEST(Colormaps, UnknownOrMalformedMapsGiveClearErrors) {
  try {
    loadColormap("no-such-map");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("available: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("viridis"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadColormap("../colormaps/gray"), Error);
  const std::string dir = test::scratchDir("cmaps");
  std::ofstream(dir + "/broken.json") << "{\"R\": [0, 255], \"G\": [0]";
  EXPECT_THROW(loadColormapFile(dir + "/broken.json", "broken"), Error);
  std::ofstream(dir + "/short.json") << R"({"R": [0, 255], "G": [0], "B": [0, 1], "I": [0, 255]})";
  EXPECT_THROW(loadColormapFile(dir + "/short.json", "short"), Error);
  std::ofstream(dir + "/order.json")
      << R"({"R": [0, 255], "G": [0, 1], "B": [0, 1], "I": [255, 0]})";
  EXPECT_THROW(loadColormapFile(dir + "/order.json", "order"), Error);
}

TEST(Defaults, WindowFromCalFieldsElseRobustPercentiles) {
  const Grid grid = Grid::make({10, 10, 10}, Mat4::identity());
  // Zeros (background) plus values 1..500 and two hot outliers.
  const Volume v = test::makeVolume(grid, [](double i, double j, double k) {
    const int n = static_cast<int>(i + 10 * j + 100 * k);
    if (n < 498) return 0.0;
    return n >= 998 ? 1e6 : static_cast<double>(n - 497);
  });
  EXPECT_EQ(defaultWindow(v, 10, 20).min, 10);
  EXPECT_EQ(defaultWindow(v, 10, 20).max, 20);
  const Window w = defaultWindow(v, 0, 0);
  EXPECT_NEAR(w.min, 0.02 * 501 + 1, 2);
  EXPECT_LT(w.max, 1e6);  // outliers do not stretch the window
  EXPECT_GT(w.max, 490);
}

TEST(Statistics, PercentilesInterpolateBetweenOrderStatistics) {
  // 0…999 shuffled, with non-finite values that must be ignored.
  std::vector<double> values;
  for (int i = 0; i < 1000; ++i) values.push_back((i * 617) % 1000);
  values.push_back(std::nan(""));
  values.push_back(INFINITY);
  const double fractions[] = {0.0, 0.5, 0.999, 1.0, 0.25};
  const auto p = percentiles(values, fractions);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_DOUBLE_EQ(p[0], 0);
  EXPECT_DOUBLE_EQ(p[1], 499.5);  // between the 499th and 500th
  EXPECT_NEAR(p[2], 998.001, 1e-9);
  EXPECT_DOUBLE_EQ(p[3], 999);
  EXPECT_DOUBLE_EQ(p[4], 249.75);
  EXPECT_EQ(percentiles({}, fractions), std::vector<double>(5, 0.0));
}

}  // namespace
}  // namespace boldray
