// `boldray bench --live`: the latency of a live run, from a volume's file being complete (renamed
// into the followed folder) to its picture — read, realigned, the model updated and its map drawn
// in a combined frame at the bench's size — as `render --follow` and the viewer take it. Runs of
// `synth --live` (1 mm of head motion) on a 64×64×40 EPI grid of 3.5 mm and on fMRIPrep's 2 mm
// MNI grid (97×115×97), written first into a folder of their own; a writer thread then renames
// them into the followed folder one at a time, each once the last one's picture is drawn and
// 20 ms have passed, so that every figure is one volume's and none waits behind another.
// Medians and the worst over the run, with the median of each stage.

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench_measure.h"
#include "boldray/engine/live_run.h"
#include "boldray/engine/session.h"
#include "boldray/engine/synth.h"

namespace boldray::cli {
namespace {

namespace fs = std::filesystem;

struct LiveShape {
  const char* name;
  std::array<std::int64_t, 3> dims;
  double spacingMm;
  std::int64_t volumes;
};

struct LiveFigures {
  std::vector<double> total, read, realign, model, picture;
};

/// Follows `volumes` files of `made` moved into `follow` one at a time, drawing each.
LiveFigures followRun(const std::string& made, const std::string& follow, std::int64_t volumes,
                      const BenchOptions& o) {
  engine::LoadOptions load;
  load.anatPath = made + "/anat.nii.gz";
  load.eventsPath = made + "/events.tsv";
  engine::FollowOptions follow_;
  follow_.dir = follow;
  follow_.timeoutSeconds = 10;
  engine::LiveRun live(load, follow_);
  engine::RenderSession session(live.study());
  engine::ViewOptions view = benchView(o);
  view.renderer = o.renderer;
  std::mutex mutex;
  std::condition_variable drawn;
  std::int64_t done = 0;
  std::vector<Clock::time_point> placed(static_cast<std::size_t>(volumes));
  std::thread writer([&] {
    for (std::int64_t t = 0; t < volumes; ++t) {
      {
        std::unique_lock lock(mutex);
        drawn.wait(lock, [&] { return done == t; });
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const std::string name = engine::liveVolumeName(t);
      fs::copy_file(made + "/" + name, follow + "/." + name + ".part");
      {
        std::lock_guard lock(mutex);
        placed[std::size_t(t)] = Clock::now();  // the moment the rename makes it complete
      }
      fs::rename(follow + "/." + name + ".part", follow + "/" + name);
    }
  });
  LiveFigures f;
  Frame frame;
  std::size_t shown = 0;
  while (shown < std::size_t(volumes) && live.next()) {
    if (live.volumes().size() == shown) continue;
    const auto drawStart = Clock::now();
    session.studyChanged();
    session.set({}, view, RenderMode::Combined, engine::kModelMapTime);
    session.render(frame);
    const auto end = Clock::now();
    const engine::LiveVolume& v = live.volumes()[shown];
    std::lock_guard lock(mutex);
    f.total.push_back(1000 * seconds(placed[shown], end));
    f.read.push_back(v.readMs);
    f.realign.push_back(v.realignMs);
    f.model.push_back(v.modelMs);
    f.picture.push_back(1000 * seconds(drawStart, end));
    ++shown;
    done = std::int64_t(shown);
    drawn.notify_all();
  }
  {
    std::lock_guard lock(mutex);
    done = volumes;  // the writer is not left waiting on a run that ended early
    drawn.notify_all();
  }
  writer.join();
  if (shown < std::size_t(volumes))
    throw Error("bench --live: the follower took " + std::to_string(shown) + " of " +
                std::to_string(volumes) + " volumes");
  return f;
}

}  // namespace

void runLiveBench(const BenchOptions& o) {
  const LiveShape shapes[] = {{"EPI 64x64x40, 3.5 mm", {64, 64, 40}, 3.5, 80},
                              {"fMRIPrep MNI 97x115x97, 2 mm", {97, 115, 97}, 2.0, 40}};
  const std::string root =
      (fs::temp_directory_path() / ("boldray-bench-live-" + std::to_string(::getpid()))).string();
  nlohmann::json rows = nlohmann::json::array();
  std::string table =
      "\n### Live run latency (" + o.size + " combined frame, " + o.renderer +
      " renderer; from a volume's file complete to its picture)\n\n"
      "| grid | volumes | median ms | worst ms | read | realign | model | picture |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const LiveShape& shape : shapes) {
    const std::string made = root + "/made", follow = root + "/follow";
    fs::remove_all(root);
    fs::create_directories(follow);
    engine::LiveSynthSpec spec;
    spec.run.dims = shape.dims;
    spec.run.spacingMm = shape.spacingMm;
    spec.run.timePoints = shape.volumes;
    spec.motionMm = 1;
    spec.paceSeconds = 0;
    Warnings warnings;
    engine::synthesizeLive(spec, made, 1, engine::kRealAnatomyPath, warnings);
    const LiveFigures f = followRun(made, follow, shape.volumes, o);
    const Stats total = stats(f.total);
    const double read = stats(f.read).median, realign = stats(f.realign).median,
                 model = stats(f.model).median, picture = stats(f.picture).median;
    rows.push_back({{"grid", shape.name},
                    {"volumes", shape.volumes},
                    {"median_ms", total.median},
                    {"worst_ms", total.max},
                    {"read_ms", read},
                    {"realign_ms", realign},
                    {"model_ms", model},
                    {"picture_ms", picture}});
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %lld | %.0f | %.0f | %.1f | %.1f | %.1f | %.1f |\n",
                  shape.name, static_cast<long long>(shape.volumes), total.median, total.max, read,
                  realign, model, picture);
    table += line;
  }
  fs::remove_all(root);
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"size", o.size}, {"rows", rows}}.dump(2).c_str());
    return;
  }
  std::printf("%s", table.c_str());
}

}  // namespace boldray::cli
