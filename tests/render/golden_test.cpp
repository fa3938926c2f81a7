// Golden images where no formula exists, as data (Filament's renderdiff presubmit.json):
// tests/render/golden/scenes.json lists the scenes, each with its PNG and a tolerance per
// backend; one test draws every scene with every backend of the engine's registry and compares
// per pixel. On failure the actual and diff images are written to the build folder. Expected
// images change only through scripts/update-golden-images.sh (BOLDRAY_UPDATE_GOLDEN=1, refused
// when CI is set), which writes the reference renderer's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "boldray/engine/backends.h"
#include "boldray/io/png.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

/// How far one backend's picture may be from the golden one, of 255 per channel.
struct Tolerance {
  double max = 255, p999 = 255, mean = 0;
};

struct Difference {
  int worst = 0;
  double p999 = 0, mean = 0;
  io::Rgb8Image diff;
};

Difference differenceOf(const io::Rgb8Image& actual, const io::Rgb8Image& expected) {
  Difference d;
  d.diff = actual;
  std::vector<int> all(actual.rgb.size());
  double sum = 0;
  for (std::size_t i = 0; i < actual.rgb.size(); ++i) {
    all[i] = std::abs(int(actual.rgb[i]) - int(expected.rgb[i]));
    d.worst = std::max(d.worst, all[i]);
    sum += all[i];
    d.diff.rgb[i] = static_cast<std::uint8_t>(std::min(255, all[i] * 16));
  }
  d.mean = sum / static_cast<double>(all.size());
  std::sort(all.begin(), all.end());
  d.p999 = all[static_cast<std::size_t>(0.999 * static_cast<double>(all.size() - 1))];
  return d;
}

RenderMode modeNamed(const std::string& name) {
  for (RenderMode m : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined})
    if (renderModeName(m) == name) return m;
  throw std::runtime_error("scenes.json: unknown mode '" + name + "'");
}

/// The scene a golden entry names, drawn by `backend` at `size`².
io::Rgb8Image draw(const nlohmann::json& entry, Renderer& backend) {
  if (entry["scene"] != "phantom")
    throw std::runtime_error("scenes.json: unknown scene '" + entry["scene"].dump() + "'");
  const test::TestScene t = test::phantomScene();
  const OrbitCamera camera = test::phantomCamera(t);
  RenderParams p;
  p.mode = modeNamed(entry["mode"]);
  p.background = {0.05f, 0.05f, 0.1f};
  const int size = entry["size"];
  Frame frame(size, size);
  backend.renderScene(t.scene, camera, p, frame);
  return toRgb8(frame);
}

TEST(Golden, EveryScenePngOnEveryBackendOfTheRegistry) {
  const std::string folder = test::testSourceDir() + "/render/golden";
  std::ifstream file(folder + "/scenes.json");
  ASSERT_TRUE(file) << folder << "/scenes.json";
  const nlohmann::json scenes = nlohmann::json::parse(file)["scenes"];
  ASSERT_FALSE(scenes.empty());
  std::vector<std::string> backends = engine::rendererNames();
  backends.erase(std::remove(backends.begin(), backends.end(), "auto"), backends.end());
  const char* update = std::getenv("BOLDRAY_UPDATE_GOLDEN");
  const bool updating = update && std::string(update) == "1";
  // CI compares with the images in the repo; it never makes them (an update there would pass
  // whatever the renderer draws).
  if (updating)
    ASSERT_EQ(std::getenv("CI"), nullptr) << "BOLDRAY_UPDATE_GOLDEN is refused when CI is set";
  for (const nlohmann::json& entry : scenes) {
    const std::string name = entry["name"];
    const std::string expectedPath = folder + "/" + name + ".png";
    if (updating) {
      const auto reference = engine::makeRenderer("reference");
      io::writePng(expectedPath, draw(entry, *reference));
      std::printf("updated %s\n", expectedPath.c_str());
      continue;
    }
    ASSERT_TRUE(std::filesystem::exists(expectedPath)) << expectedPath;
    const io::Rgb8Image expected = io::readPng(expectedPath);
    for (const std::string& backendName : backends) {
      SCOPED_TRACE(name + " on " + backendName);
      ASSERT_TRUE(entry["backends"].contains(backendName))
          << "scenes.json: scene '" << name << "' gives backend '" << backendName
          << "' (in the registry) no tolerance";
      const nlohmann::json& limits = entry["backends"][backendName];
      Tolerance tolerance;
      tolerance.max = limits.value("max", 255.0);
      tolerance.p999 = limits.value("p999", 255.0);
      tolerance.mean = limits.at("mean").get<double>();
      const auto backend = engine::makeRenderer(backendName);
      const io::Rgb8Image actual = draw(entry, *backend);
      ASSERT_EQ(expected.width, actual.width);
      ASSERT_EQ(expected.height, actual.height);
      // The images must also show something: a blank render is never golden.
      int lit = 0;
      for (std::size_t i = 0; i < actual.rgb.size(); i += 3)
        lit += actual.rgb[i] > 40 || actual.rgb[i + 1] > 40;
      EXPECT_GT(lit, 300) << "(nearly) blank";
      const Difference d = differenceOf(actual, expected);
      std::printf("[golden] %s on %s: max %d/255, 99.9%% %g/255, mean %.4f/255\n", name.c_str(),
                  backendName.c_str(), d.worst, d.p999, d.mean);
      if (d.worst > tolerance.max || d.p999 > tolerance.p999 || d.mean > tolerance.mean) {
        const std::string outDir = test::testBinaryDir() + "/golden_failures";
        std::filesystem::create_directories(outDir);
        const std::string stem = outDir + "/" + name + "_" + backendName;
        io::writePng(stem + "_actual.png", actual);
        io::writePng(stem + "_diff.png", d.diff);
        ADD_FAILURE() << "max " << d.worst << ", 99.9% " << d.p999 << ", mean " << d.mean
                      << " (limits " << tolerance.max << ", " << tolerance.p999 << ", "
                      << tolerance.mean << "); actual and diff images in " << outDir;
      }
    }
  }
}

}  // namespace
}  // namespace boldray
