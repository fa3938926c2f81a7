#include "session.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "boldray/io/nifti_reader.h"
#include "live_feed.h"

namespace boldray::viewer {
namespace {

Histogram anatomyHistogram(const Volume& anatomy) {
  Histogram h;
  double lo = INFINITY, hi = -INFINITY;
  forEachVoxelValue(anatomy, [&](float v) {
    if (std::isfinite(v) && v != 0) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  });
  if (!(hi > lo)) {  // empty or constant: a unit range around what there is
    lo = std::isfinite(lo) ? lo - 0.5 : 0;
    hi = lo + 1;
  }
  h.min = lo;
  h.max = hi;
  constexpr int kBins = 128;
  std::vector<double> counts(kBins, 0);
  forEachVoxelValue(anatomy, [&](float v) {
    if (std::isfinite(v) && v != 0) {
      const int bin = std::clamp(int((v - lo) / (hi - lo) * kBins), 0, kBins - 1);
      counts[static_cast<std::size_t>(bin)] += 1;
    }
  });
  for (double c : counts) h.counts.push_back(static_cast<float>(std::log1p(c)));
  return h;
}

}  // namespace

Session::Session() = default;
Session::~Session() = default;

namespace {

/// The session's default scene and the statistics the panel shows, of its study loaded.
std::shared_ptr<Session> finishSession(std::shared_ptr<Session> s,
                                       const engine::LoadControl& control,
                                       std::chrono::steady_clock::time_point start) {
  if (control.onProgress) control.onProgress(0.95, "scene");
  s->resources = s->study->makeScene({}, 0);
  s->setClustered(s->resources->clustered);
  if (s->hasFunctional())
    s->mostActiveTime = s->study->mostActiveTimePoint(s->resources->scene.functional.threshold,
                                                      s->resources->clustered.get());
  s->histogram = anatomyHistogram(s->study->anatomy());
  s->loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace

std::shared_ptr<Session> loadSession(const engine::LoadOptions& options,
                                     const engine::LoadControl& control) {
  const auto start = std::chrono::steady_clock::now();
  auto s = std::make_shared<Session>();
  s->load = options;
  s->study = engine::Study::load(options, control);
  return finishSession(std::move(s), control, start);
}

std::shared_ptr<Session> loadLiveSession(const engine::LoadOptions& options,
                                         const engine::FollowOptions& follow,
                                         const engine::LoadControl& control) {
  const auto start = std::chrono::steady_clock::now();
  auto s = std::make_shared<Session>();
  s->load = engine::withFollowedAnatomy(options, follow);
  if (control.onProgress) control.onProgress(0.1, "anatomy");
  s->live = std::make_shared<engine::LiveRun>(s->load, follow);
  if (control.onProgress) control.onProgress(0.5, "waiting for the run's first volume");
  while (s->live->volumes().empty())
    if (!s->live->next()) throw Error(follow.dir + ": no volume arrived");
  s->study = s->live->study();
  return finishSession(std::move(s), control, start);
}

BackgroundLoad::BackgroundLoad(engine::LoadOptions options) : options_(std::move(options)) {
  engine::LoadControl control;
  control.onProgress = [this](double fraction, const char* stage) {
    fraction_ = fraction;
    std::lock_guard lock(stageMutex_);
    stage_ = stage;
  };
  result_ =
      std::async(std::launch::async, [this, control] { return loadSession(options_, control); });
}

BackgroundLoad::BackgroundLoad(engine::LoadOptions options, engine::FollowOptions follow)
    : options_(std::move(options)) {
  engine::LoadControl control;
  control.onProgress = [this](double fraction, const char* stage) {
    fraction_ = fraction;
    std::lock_guard lock(stageMutex_);
    stage_ = stage;
  };
  result_ = std::async(std::launch::async, [this, control, follow] {
    return loadLiveSession(options_, follow, control);
  });
}

BackgroundLoad::~BackgroundLoad() {
  if (result_.valid()) result_.wait();  // the loader's callback points to this object
}

bool BackgroundLoad::ready() const {
  return result_.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

std::shared_ptr<Session> BackgroundLoad::take() {
  return result_.get();
}

std::string BackgroundLoad::stage() const {
  std::lock_guard lock(stageMutex_);
  return stage_;
}

bool looksFunctional(const std::string& path) {
  return io::readNiftiInfo(path).header.volumes > 1;
}

}  // namespace boldray::viewer
