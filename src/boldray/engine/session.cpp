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
  // What changed accumulates in pending_ until the backend has been told: a call that throws
  // halfway (a time outside the run, a bad view) leaves it for the next one, so the backend
  // never draws a scene it was not told of.
  if (!renderer_ || view.renderer != rendererName_ || view.gpuMemoryMb != gpuMemoryMb_) {
    renderer_.reset();
    renderer_ = makeRenderer(view.renderer, view.gpuMemoryMb, context_);
    rendererName_ = view.renderer;
    gpuMemoryMb_ = view.gpuMemoryMb;
    pending_ = SceneChange::All;
  }
  if (!appearance_ || !(appearance == *appearance_)) {
    // The same volumes with new tables and thresholds; the time point is set on it below.
    resources_ = study_->makeScene(appearance, 0);
    appearance_ = appearance;
    mostActive_.reset();
    timeSet_ = false;
    pending_ = pending_ | SceneChange::Appearance;
  }
  double shownTime = 0;
  if (study_->hasFunctional()) {
    if (!time && !mostActive_)  // once a scene: it may scan the run
      mostActive_ = study_->defaultTime(*resources_);
    shownTime = time ? *time : *mostActive_;
    const bool map = shownTime == kModelMapTime && study_->model();
    if (!map && !(shownTime >= 0 && shownTime <= double(study_->timePoints() - 1)))
      throw Error("--time: " + std::to_string(shownTime) + " is outside 0.." +
                  std::to_string(study_->timePoints() - 1));
    if (!timeSet_ || shownTime != time_) {
      study_->setTimePoint(*resources_, shownTime);  // a fractional time interpolates
      time_ = shownTime;
      timeSet_ = true;
      pending_ = pending_ | SceneChange::TimePoint;
    }
  }
  view_ = makeView(view, *study_, resources_->scene, shownMode);
  mode_ = shownMode;
  const SceneChange told = pending_;
  if (told != SceneChange::None) renderer_->setScene(resources_->scene, told);
  pending_ = SceneChange::None;
  return told;
}

bool RenderSession::showModel(const ModelShown& shown) {
  if (!study_->showModel(shown)) return false;
  appearance_.reset();  // the scene points into the old picture
  return true;
}

void RenderSession::setTime(double time) {
  if (!study_->hasFunctional() || (timeSet_ && time == time_)) return;
  study_->setTimePoint(*resources_, time);
  time_ = time;
  timeSet_ = true;
  renderer_->setScene(resources_->scene, pending_ | SceneChange::TimePoint);
  pending_ = SceneChange::None;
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
