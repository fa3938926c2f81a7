// `boldray demo`: the main job. Makes the default data when missing, then renders, as PNGs: a run
// of real signal-to-noise (`synth --realistic`) as its model finds it (`--glm`: the map, a task
// block, the design), so the first picture is what a user's own data will look like; then the
// paper's dataset in three modes, a 36-frame turntable and the combined mode over the whole run.

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "boldray/engine/backends.h"
#include "boldray/engine/session.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "boldray/figure/design_plot.h"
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

/// The realistic run's model: its map and a time point of a task block from the left (where
/// the sphere is), and the design, into `imagesDir`. Returns the model's line.
std::string renderModel(const DemoOptions& o, const std::string& imagesDir) {
  const std::string dir = o.out + "/data/realistic";
  if (!io::fileExists(dir + "/func.nii.gz") || !io::fileExists(dir + "/events.tsv")) {
    std::fprintf(stderr, "making a run of real SNR (synth --realistic) ...\n");
    Warnings warnings;
    synthesizeRealistic(RealisticSpec{}, dir, 1, kRealAnatomyPath, warnings);
    printWarnings(warnings);
  }
  LoadOptions load;
  load.anatPath = dir + "/anat.nii.gz";
  load.funcPath = dir + "/func.nii.gz";
  load.eventsPath = dir + "/events.tsv";
  load.glm = true;
  const auto study = loadStudy(load);
  printWarnings(study->warnings());
  ViewOptions left;
  std::tie(left.width, left.height) = parseSize(o.size);
  left.azimuthDeg = 250;
  left.elevationDeg = 30;
  left.renderer = o.renderer;
  RenderSession session(*study);
  Frame frame;
  session.set({}, left, RenderMode::Combined);  // the map: the default time of a model
  session.render(frame);
  io::writePng(imagesDir + "/model.png", toRgb8(frame));
  session.set({}, left, RenderMode::Combined, 17.0);  // 34 s: the first task block's response
  session.render(frame);
  io::writePng(imagesDir + "/model_block.png", toRgb8(frame));
  figure::writeDesignPng(imagesDir + "/model_design.png", study->model()->result->design);
  return study->model()->summary();
}

void runDemo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  const auto start = std::chrono::steady_clock::now();
  const std::string imagesDir = o.out + "/images";
  fs::create_directories(imagesDir);
  const std::string model = renderModel(o, imagesDir);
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
  std::printf("boldray demo: a run of real SNR (synth --realistic) and its GLM\n  %s\n",
              model.c_str());
  std::printf("  the model's map, a task block, the design: %s/model{,_block,_design}.png\n",
              imagesDir.c_str());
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
