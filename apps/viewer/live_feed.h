#pragma once
// `view --follow`: the live run's volumes taken in on a thread of their own (read, realigned,
// modelled), and the study's changes queued for the UI thread, which runs them between frames
// while the render worker holds no frame of the study (Session::studyMutex), so that rendering
// stays interactive while volumes arrive.

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "boldray/engine/live_run.h"

namespace boldray::viewer {

class LiveFeed {
 public:
  /// Takes `live`'s next volumes until its run ends; `wake` is called (on the feed's thread)
  /// when a change is queued.
  LiveFeed(std::shared_ptr<engine::LiveRun> live, std::function<void()> wake);
  ~LiveFeed();
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  /// Runs the queued changes, in order (UI thread, the study's lock held); true when any ran.
  bool apply();
  /// The volumes taken in, as of the last apply (UI thread).
  const std::vector<engine::LiveVolume>& volumes() const { return volumes_; }
  /// Whether the run has ended (nothing new for the timeout, an error, or cancelled).
  bool ended() const { return ended_; }
  /// The feed's error or warnings since the last call (UI thread).
  std::vector<std::string> takeMessages();
  const engine::FollowOptions& follow() const { return live_->follow(); }

 private:
  void run();
  std::shared_ptr<engine::LiveRun> live_;
  std::function<void()> wake_;
  std::mutex mutex_;
  std::deque<std::function<void()>> changes_;
  std::vector<std::string> messages_;
  std::vector<engine::LiveVolume> volumes_;  // UI thread
  std::atomic<bool> ended_{false};
  std::thread thread_;
};

}  // namespace boldray::viewer
