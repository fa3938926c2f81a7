// Classification inputs: the paper's Gaussian opacity, windows, opacity correction, colour maps
// loaded from data files, and the data-driven defaults.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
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

/// CIELAB (D65) of a display (sRGB) colour: the lightness a map's claim is about.
std::array<double, 3> cielab(const Rgb& c) {
  auto linear = [](double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double r = linear(c.r), g = linear(c.g), b = linear(c.b);
  const double xyz[3] = {(0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047,
                         0.2126729 * r + 0.7151522 * g + 0.0721750 * b,
                         (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883};
  double f[3];
  for (int i = 0; i < 3; ++i) {
    constexpr double kDelta = 6.0 / 29.0;
    f[i] = xyz[i] > kDelta * kDelta * kDelta ? std::cbrt(xyz[i])
                                             : xyz[i] / (3 * kDelta * kDelta) + 4.0 / 29.0;
  }
  return {116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])};
}

TEST(Colormaps, TheFieldsMapsShipWithAKindAndASource) {
  const std::vector<std::string> available = availableColormaps();
  EXPECT_GE(available.size(), 40u);
  for (const char* name :
       {"viridis",  "cividis",    "plasma",         "inferno", "magma",    "batlow", "RdBu_r",
        "coolwarm", "hot",        "cool",           "winter",  "copper",   "bone",   "jet",
        "actc",     "red-yellow", "blue-lightblue", "Greys_r", "twilight", "turbo"})
    EXPECT_NE(std::find(available.begin(), available.end(), name), available.end()) << name;
  for (const std::string& name : available) {
    const Colormap map = loadColormap(name);
    EXPECT_NE(map.info().kind, ColormapKind::Unspecified) << name;
    EXPECT_FALSE(map.info().source.empty()) << name;
  }
  // matplotlib's viridis at its ends and middle (its _cm_listed.py table, entries 0, 128, 255),
  // to within what the file promises (breakpoints within 0.4/255, 2 decimals of 0-255).
  const Colormap viridis = loadColormap("viridis");
  const double promised = 0.41 / 255;
  EXPECT_NEAR(viridis.table()[0].r, 0.267004, promised);
  EXPECT_NEAR(viridis.table()[0].b, 0.329415, promised);
  EXPECT_NEAR(viridis.table()[128].g, 0.566949, promised);
  EXPECT_NEAR(viridis.table()[255].r, 0.993248, promised);
}

TEST(Colormaps, LightnessIsMonotoneWhereAMapSaysSo) {
  int claimed = 0;
  for (const std::string& name : availableColormaps()) {
    const Colormap map = loadColormap(name);
    if (map.info().lightness == Lightness::Unclaimed) continue;
    ++claimed;
    const double sign = map.info().lightness == Lightness::Increasing ? 1 : -1;
    for (int i = 1; i < Colormap::kEntries; ++i) {
      const double step = sign * (cielab(map.table()[i])[0] - cielab(map.table()[i - 1])[0]);
      ASSERT_GT(step, 0) << name << " between entries " << i - 1 << " and " << i;
    }
  }
  EXPECT_GE(claimed, 25);
  // A map that is not monotone is caught: jet's lightness rises and falls.
  const Colormap jet = loadColormap("jet");
  EXPECT_EQ(jet.info().lightness, Lightness::Unclaimed);
  EXPECT_GT(cielab(jet.lookup(0.5))[0], cielab(jet.lookup(1.0))[0] + 30);
}

TEST(Colormaps, DivergingMapsHaveALightCentreAndEndsThatDiffer) {
  int diverging = 0;
  for (const std::string& name : availableColormaps()) {
    const Colormap map = loadColormap(name);
    if (map.info().kind != ColormapKind::Diverging) continue;
    ++diverging;
    // The lightest entry near the middle, where a signed value is 0 ...
    int lightest = 0;
    for (int i = 0; i < Colormap::kEntries; ++i)
      if (cielab(map.table()[i])[0] > cielab(map.table()[lightest])[0]) lightest = i;
    EXPECT_NEAR(lightest, Colormap::kEntries / 2, Colormap::kEntries / 10) << name;
    // ... and strong + and strong − told apart (nilearn's cold_hot ends white at both).
    const auto low = cielab(map.table().front()), high = cielab(map.table().back());
    const double distance = std::hypot(low[0] - high[0], low[1] - high[1], low[2] - high[2]);
    EXPECT_GT(distance, 20) << name;  // ten just-noticeable differences (ΔE*ab 2.3)
  }
  EXPECT_GE(diverging, 8);
}

TEST(Colormaps, AMapFileIsTakenByItsPath) {
  const std::string dir = test::scratchDir("cmap-file");
  const std::string path = dir + "/mine.json";
  std::ofstream(path) << R"({"R": [0, 255], "G": [0, 0], "B": [255, 0], "kind": "diverging"})";
  const Colormap map = loadColormap(path);
  EXPECT_EQ(map.name(), path);
  EXPECT_EQ(map.info().kind, ColormapKind::Diverging);
  EXPECT_FLOAT_EQ(map.lookup(0).b, 1.0f);
  EXPECT_FLOAT_EQ(map.lookup(1).r, 1.0f);
  try {
    loadColormap(dir + "/missing.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/kind.json")
      << R"({"R": [0, 255], "G": [0, 0], "B": [0, 0], "kind": "wavy"})";
  try {
    loadColormap(dir + "/kind.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("kind"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wavy"), std::string::npos) << e.what();
  }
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
