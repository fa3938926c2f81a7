#pragma once
// A render session (ChameleonRT's set_scene / render split, one level up): a study, the scene
// resources of the options last set, one backend from the registry, and those options. Every
// front end draws through one — `boldray render`, `export` and `movie`, batch, the Python
// module, the web page — so "what changed since the last frame" is worked out here, once.
//
//   RenderSession session(study);
//   session.set(appearance, view, mode, time);  // works out the SceneChange itself
//   session.render(frame);                       // or render(gpuTarget)

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "boldray/engine/backends.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/options.h"
#include "boldray/engine/study.h"
#include "boldray/engine/view.h"
#include "boldray/render/renderer.h"

namespace boldray::engine {

/// The mode of a picture: `mode` when given, else combined with a run and structural without.
/// Throws Error when a mode that shows activity is asked for without a run.
RenderMode pictureMode(bool hasRun, std::optional<RenderMode> mode);

class RenderSession {
 public:
  /// `context`: where a GPU backend draws (its own headless context, or the caller's current
  /// one: the viewer's window, the page's WebGL2 canvas).
  explicit RenderSession(std::shared_ptr<Study> study,
                         RendererContext context = RendererContext::Headless);
  /// Over a study the caller keeps, which must outlive the session.
  explicit RenderSession(Study& study, RendererContext context = RendererContext::Headless);

  /// What the next frame shows. Makes the backend `view.renderer` names when it is another (or
  /// the first), a new scene when `appearance` differs from the last (defaulted operator==),
  /// and points the scene at `time` (default: a model's map, else the most active time point)
  /// when it moved.
  /// Throws Error for bad options: an unknown backend, a time outside the run, a bad view.
  /// Returns what changed, as the backend was told it.
  SceneChange set(const AppearanceOptions& appearance, const ViewOptions& view,
                  std::optional<RenderMode> mode = std::nullopt,
                  std::optional<double> time = std::nullopt);

  /// Draws the view last set into `frame` (resized to the view's size when it differs).
  void render(Frame& frame);
  /// The same into a GPU target, without a readback (the backend must render to one).
  void render(GpuTarget& target);

  Study& study() { return *study_; }
  const std::shared_ptr<Study>& sharedStudy() const { return study_; }
  /// Valid after the first set().
  SceneResources& resources() { return *resources_; }
  Renderer& renderer() { return *renderer_; }
  const View& view() const { return view_; }
  RenderMode mode() const { return mode_; }
  /// The time point shown (as asked, or the most active one; kModelMapTime: a model's map);
  /// 0 without a run.
  double time() const { return time_; }
  /// Points the scene at `time` and tells the backend (a movie's frames, a playback).
  void setTime(double time);
  /// Shows another contrast, threshold or extent of the study's model (Study::showModel), without
  /// fitting again; the next set() makes the scene again. Returns whether anything changed.
  bool showModel(const ModelShown& shown);
  /// The study's data changed under the session (a live run grew, its model was fitted again):
  /// the next set() makes the scene again.
  void studyChanged() { appearance_.reset(); }

  /// Writes the movie `spec` asks for from the view last set (a turntable around it, or the
  /// run from its first time point to its last) into `output`; `afterFrame(done, total)`
  /// follows each frame and may throw to cancel. Throws Error for a time movie without a run.
  void writeMovie(const MovieSpec& spec, const std::string& output,
                  const std::function<void(int, int)>& afterFrame);

 private:
  std::shared_ptr<Study> study_;
  RendererContext context_;
  std::unique_ptr<Renderer> renderer_;
  std::string rendererName_;
  double gpuMemoryMb_ = 0;
  std::unique_ptr<SceneResources> resources_;
  std::optional<AppearanceOptions> appearance_;
  RenderMode mode_ = RenderMode::Structural;
  double time_ = 0;
  bool timeSet_ = false;                     ///< resources_ points at time_
  std::optional<double> mostActive_;         ///< the default time of resources_'s scene
  SceneChange pending_ = SceneChange::None;  ///< changed, not yet told to the backend
  View view_;
};

}  // namespace boldray::engine
