// `boldray render`: one image of the anatomy, the activity, or both, to PNG.

#include <chrono>
#include <cstdio>

#include "boldray/engine/backends.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/study.h"
#include "boldray/engine/view.h"
#include "boldray/util/progress.h"
#include "cli_options.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using namespace engine;

struct RenderCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  CliViewOptions view;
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
void renderMovie(const RenderCommandOptions& o, Study& study, SceneResources& resources,
                 const View& view, Renderer& renderer) {
  MovieSpec spec;
  spec.turntable = o.movie == "turntable";
  spec.frames = o.movieFrames;
  spec.framesPerVolume = o.framesPerVolume;
  spec.fps = o.fps.value_or(spec.turntable ? 24.0 : 10.0);
  if (!spec.turntable && !study.hasFunctional()) throw Error("--movie time needs --func FILE");
  const std::int64_t timePoints = study.hasFunctional() ? study.timePoints() : 1;
  const int frames = movieFrameCount(spec, timePoints);
  Progress progress(o.movie + " movie", frames);
  writeMovie(
      spec, o.output, timePoints, view.camera, view.width, view.height,
      [&](const OrbitCamera& camera, double time, Frame& frame) {
        if (time >= 0) {
          study.setTimePoint(resources, time);
          renderer.setScene(resources.scene, SceneChange::TimePoint);
        }
        renderer.render(camera, view.params, frame);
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
  const ViewOptions viewOptions = o.view.resolve();
  // The backend first: an unknown name fails before the files are read.
  const auto renderer = makeRenderer(viewOptions.renderer);
  const auto study = Study::load(o.load);
  printWarnings(study->warnings());
  auto resources = study->makeScene(o.appearance, 0);
  double time = 0;
  if (study->hasFunctional()) {
    time = o.time ? *o.time
                  : double(study->mostActiveTimePoint(resources->scene.functional.threshold,
                                                      resources->clustered.get()));
    if (!(time >= 0 && time <= double(study->timePoints() - 1)))
      throw Error("--time: " + std::to_string(time) + " is outside 0.." +
                  std::to_string(study->timePoints() - 1));
    study->setTimePoint(*resources, time);  // a fractional time interpolates
  }
  const View view = makeView(viewOptions, *study, resources->scene, mode);
  renderer->setScene(resources->scene, SceneChange::All);
  if (!o.movie.empty()) return renderMovie(o, *study, *resources, view, *renderer);
  Frame frame(view.width, view.height);
  const auto start = std::chrono::steady_clock::now();
  renderer->render(view.camera, view.params, frame);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::writePng(o.output, toRgb8(frame));
  std::fprintf(stderr, "%s: %s mode", o.output.c_str(), std::string(renderModeName(mode)).c_str());
  if (study->hasFunctional())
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
          std::map<std::string, RenderMode>(renderModeNames().begin(), renderModeNames().end())));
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
