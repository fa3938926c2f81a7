// `boldray render`: one image of the anatomy, the activity, or both, to PNG.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "boldray/engine/backends.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/session.h"
#include "boldray/figure/study_figure.h"
#include "boldray/frontend/command_line.h"
#include "boldray/util/progress.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using namespace engine;
using frontend::CliViewOptions;

struct RenderCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  CliViewOptions view;
  frontend::ShotOptions shot;
  frontend::FurnitureOptions furniture;
  frontend::SceneOptions scene;
  std::string output;
  std::string movie;        ///< "", "turntable" or "time"
  int movieFrames = 72;     ///< turntable: frames in one turn
  int framesPerVolume = 1;  ///< time: > 1 interpolates between time points
  std::optional<double> fps;
};

/// The movie: a turntable around the view, or the run (with interpolated frames between time
/// points when asked).
void renderMovie(const RenderCommandOptions& o, RenderSession& session) {
  const Study& study = session.study();
  MovieSpec spec;
  spec.turntable = o.movie == "turntable";
  spec.frames = o.movieFrames;
  spec.framesPerVolume = o.framesPerVolume;
  spec.fps = o.fps.value_or(spec.turntable ? 24.0 : 10.0);
  const int frames = movieFrameCount(spec, study.hasFunctional() ? study.timePoints() : 1);
  Progress progress(o.movie + " movie", frames);
  session.writeMovie(spec, o.output, [&](int done, int) { progress.update(done); });
  progress.finish();
  std::fprintf(stderr, "%s: %d frames, %s movie at %.3g fps\n", o.output.c_str(), frames,
               o.movie.c_str(), spec.fps);
}

void runRender(const RenderCommandOptions& o) {
  // What fails without reading a file fails first: the mode, the view, the backend's name.
  pictureMode(hasFunctionalInput(o.load), o.shot.mode);
  const ViewOptions viewOptions = o.view.resolve();
  checkRendererName(viewOptions.renderer);
  if (!o.scene.saveScene.empty())  // before the picture: a scene names options, not data
    frontend::writeScene(o.scene.saveScene, o.load, {o.appearance, o.view, o.shot}, o.furniture);
  const auto study = loadStudy(o.load);
  printWarnings(study->warnings());
  if (study->model()) std::fprintf(stderr, "%s\n", study->model()->summary().c_str());
  RenderSession session(*study);
  session.set(o.appearance, viewOptions, o.shot.mode, o.shot.time);
  printWarnings(session.resources().warnings);
  printRendererNotice(viewOptions.renderer);
  if (!o.movie.empty()) return renderMovie(o, session);
  const auto start = std::chrono::steady_clock::now();
  figure::writePicture(o.output, session, requestOf(o.furniture), o.appearance);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const View& view = session.view();
  std::fprintf(stderr, "%s: %s mode", o.output.c_str(),
               std::string(renderModeName(session.mode())).c_str());
  if (study->model() && session.time() == engine::kModelMapTime)
    std::fprintf(stderr, ", the model's map");
  else if (study->hasFunctional())
    std::fprintf(stderr, ", time point %g, threshold %.4g", session.time(),
                 session.resources().scene.functional.threshold);
  std::fprintf(stderr, ", %dx%d in %.2f s (%s renderer)\n", view.width, view.height, seconds,
               std::string(session.renderer().name()).c_str());
}

}  // namespace

void printRendererNotice(const std::string& requested) {
  if (requested == "auto" && !engine::autoRenderer().notice.empty())
    std::fprintf(stderr, "boldray: %s\n", engine::autoRenderer().notice.c_str());
}

std::unique_ptr<Study> loadStudy(const engine::LoadOptions& load) {
  constexpr int kSteps = 1000;
  // After a second (BOLDRAY_PROGRESS_AFTER_S, for tests): a quick load prints nothing.
  const char* after = std::getenv("BOLDRAY_PROGRESS_AFTER_S");
  Progress progress("loading", kSteps, after ? std::atof(after) : 1.0);
  engine::LoadControl control;
  control.onProgress = [&](double fraction, const char* stage) {
    progress.update(std::lround(fraction * kSteps), stage);
  };
  auto study = Study::load(load, control);
  progress.finish();
  return study;
}

void printWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void addRenderCommand(CLI::App& app) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "Ray cast the anatomy and/or activity into a PNG image");
  frontend::addLoadOptions(*cmd, o->load, true);
  frontend::addShotOptions(*cmd, o->shot);
  frontend::addAppearanceOptions(*cmd, o->appearance);
  frontend::addViewOptions(*cmd, o->view);
  frontend::addFurnitureOptions(*cmd, o->furniture);
  frontend::addSceneOptions(*cmd, o->scene);
  cmd->add_option(
         "-o,--output", o->output,
         "Output PNG file (or .svg, .pdf: the picture embedded, its furniture as vectors); with "
         "--movie: NAME.mp4, NAME.gif or a folder for PNG frames")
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
