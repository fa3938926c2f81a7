// `boldray demo`: the main job. Makes the default data when missing, then renders the three
// modes, a 36-frame turntable and the combined mode over the whole run, as PNGs.

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "boldray/engine/backends.h"
#include "boldray/engine/session.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "boldray/io/file_bytes.h"
#include "boldray/util/progress.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using namespace engine;

struct DemoOptions {
  std::string out = "out";
  std::string size = "512x512";
  std::string seriesSize = "256x256";
  int dataset = 1;
  int turntableFrames = 36;
  std::string renderer = "auto";
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string frameName(const std::string& dir, const char* prefix, std::int64_t i) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%03lld.png", prefix, static_cast<long long>(i));
  return dir + "/" + name;
}

void runDemo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  const auto start = std::chrono::steady_clock::now();
  const std::string dataDir = o.out + "/data/dataset" + std::to_string(o.dataset);
  LoadOptions load;
  load.anatPath = dataDir + "/anat.nii.gz";
  load.funcPath = dataDir + "/func.nii.gz";
  if (!io::fileExists(load.anatPath) || !io::fileExists(load.funcPath)) {
    std::fprintf(stderr, "making the default data (synth --dataset %d) ...\n", o.dataset);
    Warnings warnings;
    synthesizeDataset(o.dataset, dataDir, 1, kRealAnatomyPath, warnings);
    printWarnings(warnings);
  }
  const auto study = loadStudy(load);
  printWarnings(study->warnings());
  ViewOptions still;
  std::tie(still.width, still.height) = parseSize(o.size);
  still.azimuthDeg = 135;  // from the right, behind: motor and visual activation both in view
  still.elevationDeg = 25;
  still.zoom = 1;  // the default framing already fits the brain, not its grid
  still.renderer = o.renderer;
  RenderSession session(*study);
  // The default appearance at the most active time point (the session's default time).
  session.set({}, still, RenderMode::Structural);
  const double active = session.time();
  printRendererNotice(o.renderer);
  const std::string imagesDir = o.out + "/images";
  fs::create_directories(imagesDir);
  Frame frame;
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined}) {
    session.set({}, still, mode, active);
    session.render(frame);
    io::writePng(imagesDir + "/" + std::string(renderModeName(mode)) + ".png", toRgb8(frame));
  }

  // Turntable: one full turn of the combined mode at the most active time point.
  const std::string turnDir = o.out + "/turntable";
  fs::create_directories(turnDir);
  {
    Progress progress("turntable", o.turntableFrames);
    for (int i = 0; i < o.turntableFrames; ++i) {
      ViewOptions v = still;
      v.azimuthDeg = 360.0 * i / o.turntableFrames;
      session.set({}, v, RenderMode::Combined, active);
      session.render(frame);
      io::writePng(frameName(turnDir, "frame", i), toRgb8(frame));
      progress.update(i + 1);
    }
  }

  // The whole run, combined mode, fixed view.
  const std::string seriesDir = o.out + "/timeseries";
  fs::create_directories(seriesDir);
  const std::int64_t n = study->timePoints();
  {
    Progress progress("time series", n);
    ViewOptions v = still;
    std::tie(v.width, v.height) = parseSize(o.seriesSize);
    for (std::int64_t t = 0; t < n; ++t) {
      session.set({}, v, RenderMode::Combined, static_cast<double>(t));
      session.render(frame);
      io::writePng(frameName(seriesDir, "t", t), toRgb8(frame));
      progress.update(t + 1);
    }
  }
  std::printf("boldray demo: dataset %d, %lld time points (TR %.2f s), threshold %.4g\n", o.dataset,
              static_cast<long long>(n), study->repetitionTimeSeconds(),
              session.resources().scene.functional.threshold);
  std::printf("  modes (time point %lld): %s/{structural,functional,combined}.png\n",
              static_cast<long long>(active), imagesDir.c_str());
  std::printf("  turntable: %s/frame_000..%03d.png\n", turnDir.c_str(), o.turntableFrames - 1);
  std::printf("  time series: %s/t_000..%03lld.png\n", seriesDir.c_str(),
              static_cast<long long>(n - 1));
  std::printf("  took %.1f s\n", secondsSince(start));
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "The main job: default data -> all three modes, a turntable and the whole run as PNGs");
  cmd->add_option("--out", o->out, "Output folder (data are made in OUT/data when missing)");
  cmd->add_option("--size", o->size, "Size of the mode and turntable images");
  cmd->add_option("--series-size", o->seriesSize, "Size of the time-series images");
  cmd->add_option("--dataset", o->dataset, "Default dataset (1 or 2)")
      ->check(CLI::IsMember({1, 2}));
  cmd->add_option(
      "--renderer", o->renderer,
      "Backend: auto (default: gpu where there is a GPU, else fast), fast, reference or gpu");
  cmd->add_option("--turntable-frames", o->turntableFrames, "Frames in one turn")
      ->check(CLI::Range(1, 3600));
  cmd->callback([o] { runDemo(*o); });
}

}  // namespace boldray::cli
