// `boldray render`: one image of the anatomy, the activity, or both, to PNG.

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "scene_setup.h"

namespace boldray::cli {
namespace {

struct RenderCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  ViewOptions view;
  std::optional<RenderMode> mode;
  std::optional<std::int64_t> time;
  std::string output;
};

void runRender(const RenderCommandOptions& o) {
  const RenderMode mode =
      o.mode.value_or(o.load.funcPath.empty() ? RenderMode::Structural : RenderMode::Combined);
  if (mode != RenderMode::Structural && o.load.funcPath.empty())
    throw Error(std::string("--mode ") + std::string(renderModeName(mode)) + " needs --func FILE");
  LoadedData data = loadData(o.load);
  printWarnings(data.warnings);
  auto resources = makeScene(data, o.appearance, 0);
  std::int64_t time = 0;
  if (data.functional) {
    time = o.time ? *o.time : mostActiveTimePoint(data, resources->scene.functional.threshold);
    if (time < 0 || time >= data.functional->timePoints())
      throw Error("--time: " + std::to_string(time) + " is outside 0.." +
                  std::to_string(data.functional->timePoints() - 1));
    setTimePoint(*resources, data, time);
  }
  const View view = makeView(o.view, data.anatomy.grid, mode);
  Frame frame(view.width, view.height);
  const auto renderer = makeRenderer(o.view.renderer);
  const auto start = std::chrono::steady_clock::now();
  renderer->render(resources->scene, view.camera, view.params, frame);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::writePng(o.output, toRgb8(frame));
  std::fprintf(stderr, "%s: %s mode", o.output.c_str(), std::string(renderModeName(mode)).c_str());
  if (data.functional)
    std::fprintf(stderr, ", time point %lld, threshold %.4g", static_cast<long long>(time),
                 resources->scene.functional.threshold);
  std::fprintf(stderr, ", %dx%d in %.2f s (%s renderer)\n", view.width, view.height, seconds,
               std::string(renderer->name()).c_str());
}

}  // namespace

void printWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void addRenderCommand(CLI::App& app) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "Ray cast the anatomy and/or activity into a PNG image");
  addLoadOptions(*cmd, o->load, true);
  cmd->add_option(
         "--mode", o->mode,
         "structural, functional or combined (default: combined with --func, else structural)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, RenderMode>{{"structural", RenderMode::Structural},
                                            {"functional", RenderMode::Functional},
                                            {"combined", RenderMode::Combined}}));
  cmd->add_option("--time", o->time, "Time point, 0-based (default: the most active one)");
  addAppearanceOptions(*cmd, o->appearance);
  addViewOptions(*cmd, o->view);
  cmd->add_option("-o,--output", o->output, "Output PNG file")->required();
  cmd->callback([o] { runRender(*o); });
}

}  // namespace boldray::cli
