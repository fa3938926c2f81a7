#pragma once
// What the viewer has loaded: the data of one anatomy + functional pair, the scene resources
// built from it, and the statistics the panel shows (histogram, time range). A Session is
// made on a loader thread and then shared: the render worker alone changes its scene and
// on-demand cache; the UI thread only reads what never changes after loading.

#include <atomic>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "boldray/engine/live_run.h"
#include "boldray/engine/study.h"

namespace boldray::viewer {

/// Intensity histogram of the anatomy's non-zero voxels, for the window control.
struct Histogram {
  double min = 0, max = 1;
  std::vector<float> counts;  ///< log(1 + count) per bin, so small tails stay visible
};

class LiveFeed;

struct Session {
  Session();
  ~Session();
  engine::LoadOptions load;
  std::shared_ptr<engine::Study> study;
  std::unique_ptr<engine::SceneResources> resources;  ///< the defaults; changed by the worker only
  Histogram histogram;
  std::int64_t mostActiveTime = 0;
  double loadSeconds = 0;

  const engine::StudyData& data() const { return study->data(); }
  bool hasFunctional() const { return study && study->hasFunctional(); }
  std::int64_t timePoints() const { return study->timePoints(); }

  /// `view --follow`: the live run, its feed (made by the window once it has the session), and
  /// how often the study has changed (a render request drawn from an older one makes its scene
  /// again). The render worker holds `studyMutex` while it draws from the study; the UI thread
  /// changes the study only with it held.
  std::shared_ptr<engine::LiveRun> live;
  std::unique_ptr<LiveFeed> feed;
  std::atomic<std::uint64_t> version{0};
  std::mutex studyMutex;

  /// With a cluster size: the activity filtered at the thresholds last drawn (the render worker
  /// sets it; the slices and readouts read it, so all show the same clusters). Null otherwise.
  std::shared_ptr<const engine::ClusteredActivity> clustered() const {
    std::lock_guard lock(clusteredMutex_);
    return clustered_;
  }
  void setClustered(std::shared_ptr<const engine::ClusteredActivity> c) {
    std::lock_guard lock(clusteredMutex_);
    clustered_ = std::move(c);
  }

 private:
  mutable std::mutex clusteredMutex_;
  std::shared_ptr<const engine::ClusteredActivity> clustered_;
};

/// Loads a session; throws boldray::Error on a bad file.
std::shared_ptr<Session> loadSession(const engine::LoadOptions& options,
                                     const engine::LoadControl& control = {});

/// A live run's session (`view --follow`): the anatomy, and the run from its first volume, which
/// the load waits for (up to the follow timeout; then an Error).
std::shared_ptr<Session> loadLiveSession(const engine::LoadOptions& options,
                                         const engine::FollowOptions& follow,
                                         const engine::LoadControl& control = {});

/// A load running on its own thread, so the window stays responsive.
class BackgroundLoad {
 public:
  explicit BackgroundLoad(engine::LoadOptions options);
  /// A live run's (loadLiveSession).
  BackgroundLoad(engine::LoadOptions options, engine::FollowOptions follow);
  ~BackgroundLoad();
  /// True once the load has finished, with success or an error.
  bool ready() const;
  /// The loaded session; throws the load's error. Call once, after `ready()`.
  std::shared_ptr<Session> take();
  double fraction() const { return fraction_.load(); }
  std::string stage() const;
  const engine::LoadOptions& options() const { return options_; }

 private:
  engine::LoadOptions options_;
  std::atomic<double> fraction_{0};
  mutable std::mutex stageMutex_;
  std::string stage_ = "starting";
  std::future<std::shared_ptr<Session>> result_;
};

/// Which of the two layers a dropped or chosen file should be: a 4D file with more than one
/// volume is a functional run, anything else an anatomy. Throws on an unreadable header.
bool looksFunctional(const std::string& path);

}  // namespace boldray::viewer
