#include "render_worker.h"

#include <algorithm>
#include <chrono>

#include "boldray/util/error.h"
#include "movie.h"

namespace boldray::viewer {

RenderWorker::RenderWorker(std::unique_ptr<Renderer> renderer,
                           const std::vector<Colormap>* colormaps, std::function<void()> onFrame)
    : renderer_(std::move(renderer)),
      colormaps_(colormaps),
      onFrame_(std::move(onFrame)),
      thread_([this] { run(); }) {}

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
    job.total = cli::movieFrameCount(job.spec, session.timePoints());
    cli::writeMovie(
        job.spec, job.path, session.timePoints(), request.camera, request.width, request.height,
        [&](const OrbitCamera& camera, double time, Frame& frame) {
          if (time >= 0) cli::setTimePoint(*session.resources, session.data, time);
          renderer_->render(sceneFor(session, request.settings, *colormaps_), camera, params,
                            frame);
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

void RenderWorker::run() {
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
      Session& session = *request.session;
      if (session.hasFunctional())
        cli::setTimePoint(
            *session.resources, session.data,
            static_cast<double>(request.settings.time) + request.settings.timeFraction);
      const Scene scene = sceneFor(session, request.settings, *colormaps_);
      RenderParams params = renderParamsFor(session, request.settings);
      // Reduced frames also sample every other step (VTK's InteractiveSampleDistance); opacity
      // correction keeps their look.
      if (!request.fullResolution) params.stepVoxels = std::min(2 * params.stepVoxels, 4.0);
      if (frame.width != request.width || frame.height != request.height)
        frame = Frame(request.width, request.height);
      if (request.movie) {
        exportMovie(request, params);
      } else {
        renderer_->render(scene, request.camera, params, frame);
        if (!request.savePath.empty()) io::writePng(request.savePath, toRgb8(frame));
      }
    } catch (const std::exception& e) {
      result.error = e.what();
    }
    result.renderMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result.frame = frame;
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
