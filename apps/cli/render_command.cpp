// `boldray render`: one image of the anatomy, the activity, or both, to PNG.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "boldray/engine/backends.h"
#include "boldray/engine/live_run.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/session.h"
#include "boldray/figure/study_figure.h"
#include "boldray/frontend/command_line.h"
#include "boldray/io/file_bytes.h"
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
  FollowOptions follow;
  std::string saveLive;  ///< --follow: the live model's maps and the motion written here at the end
};

/// The live run's motion: a row per volume, as realignment reports it, with its framewise
/// displacement and whether it was flagged.
void writeLiveMotion(const std::string& path, const LiveRun& live) {
  std::string tsv =
      "trans_x\ttrans_y\ttrans_z\trot_x\trot_y\trot_z\tframewise_displacement\tflagged\tcensored\n";
  for (const LiveVolume& v : live.volumes()) {
    char row[200];
    const Vec3 &t = v.motion.translationMm, &r = v.motion.rotationRad;
    std::snprintf(row, sizeof row, "%.6f\t%.6f\t%.6f\t%.8f\t%.8f\t%.8f\t%.6f\t%d\t%d\n", t.x, t.y,
                  t.z, r.x, r.y, r.z, v.framewiseDisplacementMm, v.flagged ? 1 : 0,
                  v.censored ? 1 : 0);
    tsv += row;
  }
  io::writeFileAtomically(path, tsv);
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(values.size() / 2),
                   values.end());
  return values[values.size() / 2];
}

/// `render --follow`: the picture of the live run written again for each volume taken in.
void renderLive(const RenderCommandOptions& o) {
  if (!o.movie.empty()) throw Error("--follow draws a picture per volume: give no --movie");
  const ViewOptions viewOptions = o.view.resolve();
  checkRendererName(viewOptions.renderer);
  LiveRun live(withFollowedAnatomy(o.load, o.follow), o.follow);
  printWarnings(live.takeWarnings());
  std::fprintf(stderr, "following %s (ends after %g s without a volume)\n", o.follow.dir.c_str(),
               o.follow.timeoutSeconds);
  RenderSession session(live.study());
  std::vector<double> latencies;
  std::size_t shown = 0;
  while (live.next()) {
    printWarnings(live.takeWarnings());
    if (live.volumes().size() == shown) continue;  // refused, or held for the reference
    const auto drawStart = std::chrono::steady_clock::now();
    session.studyChanged();
    session.set(o.appearance, viewOptions, o.shot.mode, kModelMapTime);
    figure::writePicture(o.output, session, requestOf(o.furniture), o.appearance);
    const auto done = std::chrono::steady_clock::now();
    for (; shown < live.volumes().size(); ++shown) {
      const LiveVolume& v = live.volumes()[shown];
      latencies.push_back(std::chrono::duration<double, std::milli>(done - v.found).count());
    }
    const LiveVolume& v = live.volumes().back();
    const ModelPicture* model = live.study()->model();
    std::fprintf(stderr,
                 "%s: volume %zu, FD %.2f mm%s; %zu voxels shown; %.0f ms (read %.0f, realign "
                 "%.0f, model %.0f, picture %.0f)\n",
                 v.path.c_str(), shown, v.framewiseDisplacementMm,
                 v.censored  ? " (flagged, censored)"
                 : v.flagged ? " (flagged)"
                             : "",
                 model ? model->shown.size() : std::size_t{0}, latencies.back(), v.readMs,
                 v.realignMs, v.modelMs,
                 std::chrono::duration<double, std::milli>(done - drawStart).count());
  }
  printWarnings(live.takeWarnings());
  if (live.volumes().empty()) throw Error(o.follow.dir + ": no volume arrived");
  std::size_t flagged = 0;
  for (const LiveVolume& v : live.volumes()) flagged += v.flagged;
  std::fprintf(stderr,
               "the run ended: %zu volumes (%zu flagged); from a file complete to its picture "
               "%.0f ms median, %.0f ms worst\n",
               live.volumes().size(), flagged, median(latencies),
               *std::max_element(latencies.begin(), latencies.end()));
  if (const ModelPicture* model = live.study()->model(); model && live.result())
    std::fprintf(stderr, "%s\n", model->summary().c_str());
  if (!o.saveLive.empty()) {
    std::filesystem::create_directories(o.saveLive);
    writeLiveMotion(o.saveLive + "/live_motion.tsv", live);
    if (live.result()) {
      GlmOptions glm = glmOptionsOf(o.load);
      glm.funcPath = o.follow.dir + "/live_bold.nii";  // the outputs' prefix: live_
      // The live model's drift (model/live_glm.h), as the JSON beside the maps says it.
      const model::DesignMatrix& design = live.result()->design;
      glm.model.design.drift = model::Drift::Polynomial;
      glm.model.design.driftOrder =
          int(std::count(design.kinds.begin(), design.kinds.end(), model::ColumnKind::Drift));
      writeGlmOutputs(*live.result(), glm, o.saveLive);
    }
  }
}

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
  if (!o.follow.dir.empty()) return renderLive(o);
  if (o.load.anatPath.empty() && !o.load.anatMemory) throw Error("--anat is required");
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
  frontend::addLoadOptions(*cmd, o->load, false);  // with --follow, DIR/anat.nii.gz by default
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
  frontend::addFollowOptions(*cmd, o->follow);
  cmd->add_option("--save-live", o->saveLive,
                  "--follow: when the run ends, write the live model's maps (as boldray glm "
                  "writes them, prefix live_) and the motion (live_motion.tsv) into this folder")
      ->needs("--follow");
  cmd->callback([o] { runRender(*o); });
}

}  // namespace boldray::cli
