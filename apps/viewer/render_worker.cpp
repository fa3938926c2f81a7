#include "render_worker.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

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

void RenderWorker::exportMovie(const RenderRequest& request, engine::RenderSession& picture) {
  MovieJob& job = *request.movie;
  try {
    job.total = engine::movieFrameCount(job.spec, request.session->timePoints());
    picture.writeMovie(job.spec, job.path, [&](int done, int) {
      job.done = done;
      if (job.cancel) throw Error("cancelled: " + job.path + " was not written");
    });
  } catch (const std::exception& e) {
    job.error = e.what();
  }
  job.finished = true;
}

engine::RenderSession& RenderWorker::setPicture(const RenderRequest& request) {
  Session& session = *request.session;
  if (!picture_ || lastSession_ != request.session) {
    const bool inWindow = gpuContext_ && rendererName_ == "gpu";
    picture_.reset();  // the old backend goes first (its GL objects, in this thread's context)
    picture_ = std::make_unique<engine::RenderSession>(
        *session.study,
        inWindow ? engine::RendererContext::Current : engine::RendererContext::Headless);
    lastSession_ = request.session;
    lastVersion_ = session.version;
  }
  if (session.version != lastVersion_) {  // a live run grew: its scene is made again
    picture_->studyChanged();
    lastVersion_ = session.version;
  }
  // The view as `boldray render` options: the picture is the copied command's by construction.
  const frontend::PictureOptions o = pictureOptions(session, request.settings, request.control,
                                                    *colormaps_, request.width, request.height);
  engine::ViewOptions view = o.view.resolve();
  view.renderer = rendererName_;
  // Reduced frames also sample every other step (VTK's InteractiveSampleDistance); opacity
  // correction keeps their look.
  if (!request.fullResolution) view.stepVoxels = std::min(2 * view.stepVoxels, 4.0);
  // A live run's model shows the same (its next volumes' pictures too: ViewerApp::pollLive).
  const auto model = session.study->sharedModel();
  if (session.load.glm || (session.live && model && !model->result->fit.voxels.empty()))
    picture_->showModel(request.settings.modelShown);
  picture_->set(o.appearance, view, o.shot.mode, o.shot.time);
  // Clusters follow the thresholds; the slices show the ones drawn.
  if (session.hasFunctional()) session.setClustered(picture_->resources().clustered);
  return *picture_;
}

void RenderWorker::run() {
  try {
    if (gpuContext_ && rendererName_ == "gpu") {
      gpuContext_(true);
      gpuFrames_ = std::make_unique<GpuFrames>();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray view: %s\n", e.what());
  }
  serve();
  // GL objects go while this thread's context is still current.
  gpuFrames_.reset();
  picture_.reset();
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
      // The study is not changed while it is drawn (a live run's volumes wait for the frame).
      std::lock_guard study(request.session->studyMutex);
      engine::RenderSession& picture = setPicture(request);
      if (request.movie) {
        exportMovie(request, picture);
      } else if (request.figure) {
        const frontend::PictureOptions o =
            pictureOptions(*request.session, request.settings, request.control, *colormaps_,
                           request.width, request.height);
        if (request.figure->layout.empty()) {
          figure::writePicture(request.savePath, picture, *request.figure, o.appearance);
        } else {
          engine::ViewOptions view = o.view.resolve();
          view.renderer = rendererName_;
          figure::writeFigure(request.savePath, picture, o.appearance, view, o.shot.mode,
                              o.shot.time, *request.figure);
        }
      } else if (gpuFrames_ && request.savePath.empty()) {
        unsigned shown = 0, waiting = 0;
        {
          std::lock_guard lock(mutex_);
          shown = shownTexture_;
          waiting = done_ ? done_->gpuTexture : 0;
        }
        const engine::View& view = picture.view();
        result.gpuTexture = gpuFrames_->draw(picture.renderer(), view.camera, view.params,
                                             view.width, view.height, shown, waiting);
      } else {
        picture.render(frame);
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
