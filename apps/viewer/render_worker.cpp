#include "render_worker.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "boldray/backends/gl/gl_renderer.h"
#include "boldray/engine/backends.h"
#include "boldray/util/error.h"
#include "gpu_frames.h"

namespace boldray::viewer {

RenderWorker::RenderWorker(const std::string& rendererName, const std::vector<Colormap>* colormaps,
                           std::function<void()> onFrame, std::function<void(bool)> gpuContext)
    : rendererName_(rendererName),
      colormaps_(colormaps),
      onFrame_(std::move(onFrame)),
      gpuContext_(std::move(gpuContext)) {
  engine::checkRendererName(rendererName);
  thread_ = std::thread([this] { run(); });
}

RenderWorker::~RenderWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void RenderWorker::submit(RenderRequest request) {
  {
    std::lock_guard lock(mutex_);
    if (!queue_.empty() && queue_.back().savePath.empty() && !queue_.back().movie)
      queue_.pop_back();
    queue_.push_back(std::move(request));
  }
  wake_.notify_one();
}

std::optional<RenderResult> RenderWorker::poll() {
  std::lock_guard lock(mutex_);
  std::optional<RenderResult> result = std::move(done_);
  done_.reset();
  if (result && result->gpuTexture) shownTexture_ = result->gpuTexture;
  return result;
}

bool RenderWorker::idle() const {
  std::lock_guard lock(mutex_);
  return queue_.empty() && !busy_ && !done_;
}

void RenderWorker::exportMovie(const RenderRequest& request, const RenderParams& params) {
  MovieJob& job = *request.movie;
  try {
    Session& session = *request.session;
    job.total = engine::movieFrameCount(job.spec, session.timePoints());
    engine::writeMovie(
        job.spec, job.path, session.timePoints(), request.camera, request.width, request.height,
        [&](const OrbitCamera& camera, double time, Frame& frame) {
          if (time >= 0) {
            session.study->setTimePoint(*session.resources, time);
            renderer_->setScene(sceneFor(session, request.settings, *colormaps_),
                                SceneChange::TimePoint);
          }
          renderer_->render(camera, params, frame);
        },
        [&](int done, int) {
          job.done = done;
          if (job.cancel) throw Error("cancelled: " + job.path + " was not written");
        });
  } catch (const std::exception& e) {
    job.error = e.what();
  }
  job.finished = true;
}

void RenderWorker::setScene(const RenderRequest& request) {
  Session& session = *request.session;
  const ViewSettings& s = request.settings;
  SceneChange changes = SceneChange::None;
  if (session.hasFunctional()) {
    // Clusters follow the thresholds: filtered again when they move, then shared with the
    // slices so that both show the same clusters.
    FunctionalLayer& f = session.resources->scene.functional;
    const FunctionalLayer wanted = activationLayer(s, *colormaps_);
    f.threshold = wanted.threshold;
    f.negativeThreshold = wanted.negativeThreshold;
    f.negativeColormap = wanted.negativeColormap;
    session.study->updateClusters(*session.resources);
    if (session.resources->clustered.get() != lastClustered_) {
      session.setClustered(session.resources->clustered);
      lastClustered_ = session.resources->clustered.get();
      changes = changes | SceneChange::TimePoint;
    }
    session.study->setTimePoint(*session.resources, static_cast<double>(s.time) + s.timeFraction);
  }
  if (lastSession_ != request.session || !lastSettings_) {
    changes = SceneChange::All;
  } else {
    if (lastSettings_->time != s.time || lastSettings_->timeFraction != s.timeFraction)
      changes = changes | SceneChange::TimePoint;
    ViewSettings appearance = s;
    appearance.time = lastSettings_->time;
    appearance.timeFraction = lastSettings_->timeFraction;
    if (!(appearance == *lastSettings_)) changes = changes | SceneChange::Appearance;
  }
  lastSession_ = request.session;
  lastSettings_ = s;
  renderer_->setScene(sceneFor(session, s, *colormaps_), changes);
}

void RenderWorker::run() {
  try {
    if (gpuContext_ && rendererName_ == "gpu") {
      gpuContext_(true);
      renderer_ = engine::makeRenderer("gpu", engine::ViewOptions{}.gpuMemoryMb,
                                       engine::RendererContext::Current);
      gpuFrames_ = std::make_unique<GpuFrames>();
    } else {
      renderer_ = engine::makeRenderer(rendererName_);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray view: %s\n", e.what());
  }
  serve();
  // GL objects go while this thread's context is still current.
  gpuFrames_.reset();
  renderer_.reset();
  if (gpuContext_ && rendererName_ == "gpu") gpuContext_(false);
}

void RenderWorker::serve() {
  Frame frame;
  for (;;) {
    RenderRequest request;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      request = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    RenderResult result;
    const auto start = std::chrono::steady_clock::now();
    try {
      if (!renderer_) throw Error("no renderer: '" + rendererName_ + "' could not be made");
      Session& session = *request.session;
      setScene(request);
      RenderParams params = renderParamsFor(session, request.settings);
      // Reduced frames also sample every other step (VTK's InteractiveSampleDistance); opacity
      // correction keeps their look.
      if (!request.fullResolution) params.stepVoxels = std::min(2 * params.stepVoxels, 4.0);
      if (frame.width != request.width || frame.height != request.height)
        frame = Frame(request.width, request.height);
      if (request.movie) {
        exportMovie(request, params);
        lastSettings_.reset();  // the movie moved the time point: tell the next scene whole
      } else if (gpuFrames_ && request.savePath.empty()) {
        unsigned shown = 0, waiting = 0;
        {
          std::lock_guard lock(mutex_);
          shown = shownTexture_;
          waiting = done_ ? done_->gpuTexture : 0;
        }
        result.gpuTexture = gpuFrames_->draw(*renderer_, request.camera, params, request.width,
                                             request.height, shown, waiting);
      } else {
        renderer_->render(request.camera, params, frame);
        if (!request.savePath.empty()) io::writePng(request.savePath, toRgb8(frame));
      }
    } catch (const std::exception& e) {
      result.error = e.what();
    }
    result.renderMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!result.gpuTexture) result.frame = frame;
    result.request = std::move(request);
    {
      std::lock_guard lock(mutex_);
      done_ = std::move(result);
      busy_ = false;
    }
    if (onFrame_) onFrame_();
  }
}

}  // namespace boldray::viewer
