#include "boldray/engine/shot.h"

#include "boldray/engine/backends.h"

namespace boldray::engine {

RenderMode pictureMode(bool hasRun, std::optional<RenderMode> mode) {
  const RenderMode m = mode.value_or(hasRun ? RenderMode::Combined : RenderMode::Structural);
  if (m != RenderMode::Structural && !hasRun)
    throw Error("--mode " + std::string(renderModeName(m)) + " needs --func FILE");
  return m;
}

Shot prepareShot(Study& study, const AppearanceOptions& appearance, const ViewOptions& view,
                 std::optional<RenderMode> mode, std::optional<double> time) {
  Shot shot;
  shot.mode = pictureMode(study.hasFunctional(), mode);
  shot.renderer = makeRenderer(view.renderer, view.gpuMemoryMb);
  shot.resources = study.makeScene(appearance, 0);
  if (study.hasFunctional()) {
    const SceneResources& r = *shot.resources;
    shot.time =
        time ? *time
             : double(study.mostActiveTimePoint(r.scene.functional.threshold, r.clustered.get()));
    if (!(shot.time >= 0 && shot.time <= double(study.timePoints() - 1)))
      throw Error("--time: " + std::to_string(shot.time) + " is outside 0.." +
                  std::to_string(study.timePoints() - 1));
    study.setTimePoint(*shot.resources, shot.time);  // a fractional time interpolates
  }
  shot.view = makeView(view, study, shot.resources->scene, shot.mode);
  shot.renderer->setScene(shot.resources->scene, SceneChange::All);
  return shot;
}

Frame renderShot(Shot& shot) {
  Frame frame(shot.view.width, shot.view.height);
  shot.renderer->render(shot.view.camera, shot.view.params, frame);
  return frame;
}

void writeShotMovie(Study& study, Shot& shot, const MovieSpec& spec, const std::string& output,
                    const std::function<void(int, int)>& afterFrame) {
  if (!spec.turntable && !study.hasFunctional()) throw Error("--movie time needs --func FILE");
  const std::int64_t timePoints = study.hasFunctional() ? study.timePoints() : 1;
  writeMovie(
      spec, output, timePoints, shot.view.camera, shot.view.width, shot.view.height,
      [&](const OrbitCamera& camera, double time, Frame& frame) {
        if (time >= 0) {
          study.setTimePoint(*shot.resources, time);
          shot.renderer->setScene(shot.resources->scene, SceneChange::TimePoint);
        }
        shot.renderer->render(camera, shot.view.params, frame);
      },
      afterFrame);
}

}  // namespace boldray::engine
