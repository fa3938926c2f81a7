// `boldray bench --layers`: what overlay layers cost a combined frame on the fast renderer —
// dataset 1 with 0, 1, 2, 4 and 8 layers (maps of the run's activity at other time points, each on
// the run's grid turned and shifted, and with mricron-data the AAL atlas's outline), and with
// show-through. Frames per second are medians over runs; the ratio is to no layers, in the same
// run.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_measure.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/engine/study.h"
#include "boldray/engine/view.h"

namespace boldray::cli {
namespace {

constexpr const char* kAal = "/usr/share/mricron/templates/aal.nii.gz";

/// Frames per second of `scene` in `view`, median over the runs.
double framesPerSecond(Renderer& renderer, const Scene& scene, const engine::View& view,
                       const BenchOptions& o, Frame& frame, double& samples) {
  renderer.renderScene(scene, view.camera, view.params, frame);  // tables, skip grids
  std::vector<double> rates;
  for (int r = 0; r < o.runs; ++r) {
    const auto start = Clock::now();
    for (int f = 0; f < o.frames; ++f) renderer.render(view.camera, view.params, frame);
    rates.push_back(o.frames / seconds(start, Clock::now()));
  }
  const auto* fast = dynamic_cast<const cpu::FastRenderer*>(&renderer);
  samples = fast ? static_cast<double>(fast->lastFrameSamples()) : 0;
  return stats(rates).median;
}

}  // namespace

void runLayersBench(const BenchOptions& o) {
  const auto study = engine::Study::load(benchDataset(o, 1));
  engine::AppearanceOptions look;  // render's defaults: hot and cool, ±
  const bool atlas = std::filesystem::exists(kAal);
  if (atlas) look.overlays = {engine::parseOverlay(std::string(kAal) + ":labels,outline")};
  const auto resources = study->makeScene(look, 35);
  Scene scene = resources->scene;
  std::vector<OverlayLayer> labels = scene.overlays;
  // Maps: the run's activity at time points 10, 20, …, each moved 2–9 mm and turned a little
  // about z, so that no two layers share a grid.
  const Volume& run = *scene.functional.current;
  std::vector<Volume> maps;
  std::vector<Colormap> colormaps;
  maps.reserve(8);
  for (int i = 0; i < 8; ++i) {
    Volume& v = maps.emplace_back();
    const double angle = 0.05 * (i + 1);
    Mat4 turn = Mat4::identity();
    turn.m[0][0] = turn.m[1][1] = std::cos(angle);
    turn.m[0][1] = -std::sin(angle), turn.m[1][0] = std::sin(angle);
    v.grid = Grid::make(run.grid.dims, Mat4::translation({2.0 + i, -1.0 - i, 0.5 * i}) * turn *
                                           run.grid.worldFromVoxel);
    v.voxels.resize(run.voxels.size());
    const std::int64_t t = 10 * (i + 1) % study->timePoints();
    const engine::ActivityReader activity = study->activityReader(t);
    for (std::size_t k = 0; k < v.voxels.size(); ++k)
      v.voxels[k] = static_cast<float>(activity(static_cast<std::int64_t>(k)));
  }
  for (const char* name : {"viridis", "winter"}) colormaps.push_back(loadColormap(name));
  const auto mapLayer = [&](int i) {
    OverlayLayer layer;
    FunctionalLayer& f = layer.map;
    f = scene.functional;
    f.current = f.baseline = f.difference = &maps[static_cast<std::size_t>(i)];
    f.activityCells = nullptr;
    f.colormap = &colormaps[static_cast<std::size_t>(i % 2)];
    f.negativeColormap = nullptr;
    f.opacityMap = nullptr;
    f.residentKey = 0;
    f.blend = {};
    f.blendWeight = 0;
    return layer;
  };

  engine::ViewOptions vo = benchView(o);
  vo.azimuthDeg = 30;
  vo.elevationDeg = 20;
  const engine::View view = engine::makeView(vo, *study, scene, RenderMode::Combined);
  const auto [width, height] = engine::parseSize(o.size);
  Frame frame(width, height);
  const auto renderer = benchRenderer(o);
  nlohmann::json rows = nlohmann::json::array();
  std::string table = "\n### Overlay layers (dataset 1, combined, " + o.size + ", " +
                      std::string(renderer->name()) +
                      ")\n\n| layers | fps | vs none | samples (M) |\n|---|---|---|---|\n";
  double none = 0;
  const auto row = [&](const std::string& name, const Scene& s) {
    double samples = 0;
    const double fps = framesPerSecond(*renderer, s, view, o, frame, samples);
    if (none == 0) none = fps;
    rows.push_back({{"layers", name}, {"fps", fps}, {"vs_none", fps / none}, {"samples", samples}});
    char line[160];
    std::snprintf(line, sizeof line, "| %s | %.1f | %.2f | %.2f |\n", name.c_str(), fps, fps / none,
                  samples / 1e6);
    table += line;
  };
  scene.overlays.clear();
  row("none", scene);
  for (int count : {1, 2, 4, 8}) {
    scene.overlays.clear();
    for (int i = 0; i < count; ++i) scene.overlays.push_back(mapLayer(i));
    row(std::to_string(count) + " map" + (count > 1 ? "s" : ""), scene);
  }
  if (atlas) {
    scene.overlays = labels;
    row("AAL outline (labels)", scene);
  }
  scene.overlays.clear();
  Scene opaque = scene;
  opaque.anatomy.shading = true;
  opaque.anatomy.opacityScale = 0.3;
  row("none, opaque shaded anatomy", opaque);
  opaque.showThroughMm = 40;
  row("none, opaque shaded, --show-through 40", opaque);
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"size", o.size}, {"rows", rows}}.dump(2).c_str());
    return;
  }
  std::printf("%s", table.c_str());
}

}  // namespace boldray::cli
