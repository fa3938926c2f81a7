// `boldray bench --ceiling`: the fast kernel's samples per second against its packet ceiling —
// the same packets of adjacent rays through the same bricked anatomy in the same tile order,
// trilinear, classification and compositing, with nothing skipped and nothing terminated early
// (FastRenderer::setPacketCeiling). Three view directions, 1 and 2 threads, dataset 1's real
// (ch2bet-based) anatomy, structural mode at the bench's image size.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bench_measure.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/engine/study.h"
#include "boldray/engine/view.h"
#include "boldray/util/parallel.h"

namespace boldray::cli {
namespace {

struct CeilingView {
  const char* name;
  double azimuthDeg, elevationDeg;
};
// Oblique (the bench's own view), along x (from the left) and along z (from above).
constexpr CeilingView kViews[] = {{"oblique", 30, 20}, {"along x", 90, 0}, {"along z", 0, 89.9}};

/// Samples per second of `renderer` drawing `view` `frames` times; median over `runs`.
double samplesPerSecond(cpu::FastRenderer& renderer, const engine::View& view, Frame& frame,
                        const BenchOptions& o) {
  renderer.render(view.camera, view.params, frame);  // warm-up: tables, bricks, skip grids
  std::vector<double> rates;
  for (int r = 0; r < o.runs; ++r) {
    double samples = 0;
    const auto start = Clock::now();
    for (int f = 0; f < o.frames; ++f) {
      renderer.render(view.camera, view.params, frame);
      samples += static_cast<double>(renderer.lastFrameSamples());
    }
    rates.push_back(samples / seconds(start, Clock::now()));
  }
  return stats(rates).median;
}

}  // namespace

void runCeiling(const BenchOptions& o) {
  const auto study = engine::Study::load(benchDataset(o, 1));
  engine::AppearanceOptions appearance = paperAppearance();
  appearance.anatomyOpacity = o.anatomyOpacity;
  const auto scene = study->makeScene(appearance, 0);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<int> threadCounts{1};
  if (cores > 1) threadCounts.push_back(std::min(cores, 2));
  if (cores > 2) threadCounts.push_back(cores);

  nlohmann::json report;
  std::string table = "\n### Kernel against its packet ceiling (dataset 1, structural, " + o.size +
                      ", step 1, " + cpu::FastRenderer::simdTarget() +
                      ")\n\n| view | threads | ceiling samples/s | kernel samples/s | kernel / "
                      "ceiling | kernel fps |\n|---|---|---|---|---|---|\n";
  for (const CeilingView& v : kViews) {
    engine::ViewOptions vo = benchView(o);
    vo.azimuthDeg = v.azimuthDeg;
    vo.elevationDeg = v.elevationDeg;
    const engine::View view = engine::makeView(vo, *study, scene->scene, RenderMode::Structural);
    Frame frame(view.width, view.height);
    for (int threads : threadCounts) {
      double ceiling = 0, kernel = 0, samplesPerFrame = 0;
      parallel::withThreads(threads, [&] {
        cpu::FastRenderer renderer;
        renderer.setScene(scene->scene, SceneChange::All);
        renderer.setPacketCeiling(true);
        ceiling = samplesPerSecond(renderer, view, frame, o);
        renderer.setPacketCeiling(false);
        kernel = samplesPerSecond(renderer, view, frame, o);
        samplesPerFrame = static_cast<double>(renderer.lastFrameSamples());
      });
      const double fps = kernel / samplesPerFrame;
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %d | %.0fM | %.0fM | %.0f %% | %.1f |\n", v.name,
                    threads, ceiling / 1e6, kernel / 1e6, 100 * kernel / ceiling, fps);
      table += buf;
      report.push_back({{"view", v.name},
                        {"threads", threads},
                        {"ceiling_samples_per_s", ceiling},
                        {"kernel_samples_per_s", kernel},
                        {"kernel_fps", fps}});
    }
  }
  if (o.json)
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("%s", table.c_str());
}

}  // namespace boldray::cli
