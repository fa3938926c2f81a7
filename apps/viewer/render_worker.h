#pragma once
// Renders on its own thread so that the window never waits for the ray caster: the UI submits
// the picture it wants, the worker always renders the newest request, and the UI shows each
// frame as it comes. Requests that save a file are never dropped.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "boldray/engine/movie.h"
#include "boldray/engine/session.h"
#include "boldray/figure/study_figure.h"
#include "boldray/render/renderer.h"
#include "view_state.h"

namespace boldray::viewer {

/// A movie export the worker runs frame by frame (the panel's Export button); the UI reads the
/// progress and may cancel.
struct MovieJob {
  std::string path;  ///< .mp4, .gif or a folder (engine::MovieWriter)
  engine::MovieSpec spec;
  std::atomic<int> done{0}, total{0};
  std::atomic<bool> cancel{false}, finished{false};
  std::string error;  ///< read once `finished`
};

struct RenderRequest {
  std::shared_ptr<Session> session;
  ViewSettings settings;
  CameraControl control;  ///< the camera as the user moved it: what the worker draws
  OrbitCamera camera;     ///< the same framed at the view's size (what the UI picks with)
  int width = 0, height = 0;
  bool fullResolution = true;  ///< false: a reduced frame (and step) while the user interacts
  std::string savePath;        ///< non-empty: write the frame there as PNG (a screenshot)
  /// With `savePath`: a figure of this view there instead (its furniture; with a layout, its
  /// views) — `boldray render --colorbar ...` or `boldray figure` of the copied command.
  std::optional<figure::FigureRequest> figure;
  std::shared_ptr<MovieJob> movie;  ///< non-null: export a movie from this view
  std::uint64_t serial = 0;
  std::uint64_t studyVersion = 0;  ///< Session::version when asked (a live run grows)
};

struct RenderResult {
  Frame frame;
  /// GPU backend in the window: the frame as a texture of the window's context (rows bottom to
  /// top); `frame` is then empty.
  unsigned gpuTexture = 0;
  RenderRequest request;
  double renderMs = 0;
  std::string error;  ///< a failed render or save (the viewer shows it)
};

class RenderWorker {
 public:
  /// The backend `rendererName` is made on the worker thread and used only there (a GL
  /// backend's context belongs to one thread). `onFrame` runs on the worker thread after each
  /// frame (the viewer wakes its loop there). Throws the registry's error for an unknown name.
  /// `gpuContext` (renderer "gpu" in a window): makes a context that shares objects with the
  /// window's current on the calling thread (true) or releases it (false); the worker's frames
  /// then come as textures.
  RenderWorker(const std::string& rendererName, const std::vector<Colormap>* colormaps,
               std::function<void()> onFrame = {}, std::function<void(bool)> gpuContext = {});
  ~RenderWorker();
  RenderWorker(const RenderWorker&) = delete;
  RenderWorker& operator=(const RenderWorker&) = delete;

  /// Queues `request`, replacing a queued one that saves nothing.
  void submit(RenderRequest request);
  /// The newest finished frame, once.
  std::optional<RenderResult> poll();
  /// True when nothing is queued or rendering.
  bool idle() const;
  const std::string& rendererName() const { return rendererName_; }

 private:
  void run();
  void serve();  ///< the request loop
  /// The render session of the request's study, set to its picture: the engine works out what
  /// changed since the last request (a new scene for new thresholds or maps, the time point).
  engine::RenderSession& setPicture(const RenderRequest& request);
  void exportMovie(const RenderRequest& request, engine::RenderSession& picture);

  std::string rendererName_;
  /// Of the study last drawn, its backend made and used on the worker thread (in the window's
  /// context for "gpu" in a window).
  std::unique_ptr<engine::RenderSession> picture_;
  std::shared_ptr<Session> lastSession_;
  std::uint64_t lastVersion_ = 0;
  const std::vector<Colormap>* colormaps_;
  std::function<void()> onFrame_;
  std::function<void(bool)> gpuContext_;
  std::unique_ptr<class GpuFrames> gpuFrames_;  ///< worker thread only
  unsigned shownTexture_ = 0;                   ///< the GPU frame last polled (on screen)
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<RenderRequest> queue_;
  std::optional<RenderResult> done_;
  bool busy_ = false, stop_ = false;
  std::thread thread_;
};

}  // namespace boldray::viewer
