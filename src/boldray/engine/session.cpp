#include "boldray/engine/session.h"

#include <utility>

namespace boldray::engine {

RenderMode pictureMode(bool hasRun, std::optional<RenderMode> mode) {
  const RenderMode m = mode.value_or(hasRun ? RenderMode::Combined : RenderMode::Structural);
  if (m != RenderMode::Structural && !hasRun)
    throw Error("--mode " + std::string(renderModeName(m)) + " needs --func FILE");
  return m;
}

RenderSession::RenderSession(std::shared_ptr<Study> study, RendererContext context)
    : study_(std::move(study)), context_(context) {}

RenderSession::RenderSession(Study& study, RendererContext context)
    : study_(std::shared_ptr<Study>(), &study), context_(context) {}  // aliasing: not owned

SceneChange RenderSession::set(const AppearanceOptions& appearance, const ViewOptions& view,
                               std::optional<RenderMode> mode, std::optional<double> time) {
  const RenderMode shownMode = pictureMode(study_->hasFunctional(), mode);
  SceneChange changes = SceneChange::None;
  if (!renderer_ || view.renderer != rendererName_ || view.gpuMemoryMb != gpuMemoryMb_) {
    renderer_ = makeRenderer(view.renderer, view.gpuMemoryMb, context_);
    rendererName_ = view.renderer;
    gpuMemoryMb_ = view.gpuMemoryMb;
    changes = SceneChange::All;
  }
  const bool newScene = !appearance_ || !(appearance == *appearance_);
  if (newScene) {
    // The same volumes with new tables and thresholds; the time point is set on it below.
    resources_ = study_->makeScene(appearance, 0);
    appearance_ = appearance;
    changes = changes | SceneChange::Appearance;
  }
  double shownTime = 0;
  if (study_->hasFunctional()) {
    const Scene& scene = resources_->scene;
    shownTime = time ? *time
                     : double(study_->mostActiveTimePoint(scene.functional.threshold,
                                                          resources_->clustered.get()));
    if (!(shownTime >= 0 && shownTime <= double(study_->timePoints() - 1)))
      throw Error("--time: " + std::to_string(shownTime) + " is outside 0.." +
                  std::to_string(study_->timePoints() - 1));
    if (newScene || shownTime != time_) {
      study_->setTimePoint(*resources_, shownTime);  // a fractional time interpolates
      changes = changes | SceneChange::TimePoint;
    }
  }
  view_ = makeView(view, *study_, resources_->scene, shownMode);
  mode_ = shownMode;
  time_ = shownTime;
  if (changes != SceneChange::None) renderer_->setScene(resources_->scene, changes);
  return changes;
}

void RenderSession::setTime(double time) {
  if (!study_->hasFunctional() || time == time_) return;
  study_->setTimePoint(*resources_, time);
  time_ = time;
  renderer_->setScene(resources_->scene, SceneChange::TimePoint);
}

void RenderSession::render(Frame& frame) {
  if (frame.width != view_.width || frame.height != view_.height)
    frame = Frame(view_.width, view_.height);
  renderer_->render(view_.camera, view_.params, frame);
}

void RenderSession::render(GpuTarget& target) {
  renderer_->render(view_.camera, view_.params, target);
}

void RenderSession::writeMovie(const MovieSpec& spec, const std::string& output,
                               const std::function<void(int, int)>& afterFrame) {
  if (!spec.turntable && !study_->hasFunctional()) throw Error("--movie time needs --func FILE");
  const std::int64_t timePoints = study_->hasFunctional() ? study_->timePoints() : 1;
  engine::writeMovie(
      spec, output, timePoints, view_.camera, view_.width, view_.height,
      [&](const OrbitCamera& camera, double time, Frame& frame) {
        if (time >= 0) setTime(time);
        renderer_->render(camera, view_.params, frame);
      },
      afterFrame);
}

}  // namespace boldray::engine
