// `boldray render`: one image of the anatomy, the activity, or both, to PNG.

#include <chrono>
#include <cstdio>

#include "boldray/util/progress.h"
#include "commands.h"
#include "movie.h"
#include "scene_setup.h"

namespace boldray::cli {
namespace {

struct RenderCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  ViewOptions view;
  std::optional<RenderMode> mode;
  std::optional<double> time;
  std::string output;
  std::string movie;        ///< "", "turntable" or "time"
  int movieFrames = 72;     ///< turntable: frames in one turn
  int framesPerVolume = 1;  ///< time: > 1 interpolates between time points
  std::optional<double> fps;
};

/// The movie: a turntable around the view, or the run (with interpolated frames between time
/// points when asked).
void renderMovie(const RenderCommandOptions& o, LoadedData& data, SceneResources& resources,
                 RenderMode mode, Renderer& renderer) {
  MovieSpec spec;
  spec.turntable = o.movie == "turntable";
  spec.frames = o.movieFrames;
  spec.framesPerVolume = o.framesPerVolume;
  spec.fps = o.fps.value_or(spec.turntable ? 24.0 : 10.0);
  if (!spec.turntable && !data.functional) throw Error("--movie time needs --func FILE");
  const std::int64_t timePoints = data.functional ? data.functional->timePoints() : 1;
  const View view = makeView(o.view, data.anatomy.grid, mode);
  const int frames = movieFrameCount(spec, timePoints);
  Progress progress(o.movie + " movie", frames);
  writeMovie(
      spec, o.output, timePoints, view.camera, view.width, view.height,
      [&](const OrbitCamera& camera, double time, Frame& frame) {
        if (time >= 0) setTimePoint(resources, data, time);
        renderer.render(resources.scene, camera, view.params, frame);
      },
      [&](int done, int) { progress.update(done); });
  progress.finish();
  std::fprintf(stderr, "%s: %d frames, %s movie at %.3g fps\n", o.output.c_str(), frames,
               o.movie.c_str(), spec.fps);
}

void runRender(const RenderCommandOptions& o) {
  const RenderMode mode =
      o.mode.value_or(o.load.funcPath.empty() ? RenderMode::Structural : RenderMode::Combined);
  if (mode != RenderMode::Structural && o.load.funcPath.empty())
    throw Error(std::string("--mode ") + std::string(renderModeName(mode)) + " needs --func FILE");
  LoadedData data = loadData(o.load);
  printWarnings(data.warnings);
  auto resources = makeScene(data, o.appearance, 0);
  double time = 0;
  if (data.functional) {
    time =
        o.time ? *o.time : double(mostActiveTimePoint(data, resources->scene.functional.threshold));
    if (!(time >= 0 && time <= double(data.functional->timePoints() - 1)))
      throw Error("--time: " + std::to_string(time) + " is outside 0.." +
                  std::to_string(data.functional->timePoints() - 1));
    setTimePoint(*resources, data, time);  // a fractional time interpolates
  }
  const auto renderer = makeRenderer(o.view.renderer);
  if (!o.movie.empty()) return renderMovie(o, data, *resources, mode, *renderer);
  const View view = makeView(o.view, data.anatomy.grid, mode);
  Frame frame(view.width, view.height);
  const auto start = std::chrono::steady_clock::now();
  renderer->render(resources->scene, view.camera, view.params, frame);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::writePng(o.output, toRgb8(frame));
  std::fprintf(stderr, "%s: %s mode", o.output.c_str(), std::string(renderModeName(mode)).c_str());
  if (data.functional)
    std::fprintf(stderr, ", time point %g, threshold %.4g", time,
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
  cmd->add_option("--time", o->time,
                  "Time point, 0-based (default: the most active one); a fraction such as 10.5 "
                  "interpolates between its neighbours");
  addAppearanceOptions(*cmd, o->appearance);
  addViewOptions(*cmd, o->view);
  cmd->add_option("-o,--output", o->output,
                  "Output PNG file; with --movie: NAME.mp4, NAME.gif or a folder for PNG frames")
      ->required();
  cmd->add_option("--movie", o->movie,
                  "turntable (one turn around the view) or time (the whole run)")
      ->check(CLI::IsMember({"turntable", "time"}));
  cmd->add_option("--movie-frames", o->movieFrames, "Turntable: frames in one turn")
      ->check(CLI::Range(2, 36000));
  cmd->add_option("--frames-per-volume", o->framesPerVolume,
                  "Time movie: frames per time point; above 1 the frames between are "
                  "interpolated (smooth playback)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--fps", o->fps, "Movie frame rate (default 24 turntable, 10 time)")
      ->check(CLI::Range(0.1, 240.0));
  cmd->callback([o] { runRender(*o); });
}

}  // namespace boldray::cli
