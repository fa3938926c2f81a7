// `boldray bench --large`: real-size runs (an fMRIPrep-shaped and an HCP-shaped float32 run over
// the same anatomy, made by `synth --shape`): time to the first picture against `gzip -dc` of the
// same files, peak memory against the run's raw size, for each way of loading and measuring
// activity; then frame rates.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "bench_measure.h"
#include "boldray/engine/synth.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_reader.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct LargeCondition {
  const char* name;
  engine::LoadOptions load;
};

std::vector<LargeCondition> largeConditions(const engine::LoadOptions& base) {
  std::vector<LargeCondition> c(5, {"", base});
  c[0].name = "preload, difference (the paper's)";
  c[1].name = "on demand, difference";
  c[1].load.storage = TimePointStorage::OnDemand;
  c[2].name = "preload, percent change, rest blocks 30/30 s";
  c[2].load.activity.measure = ActivityMeasure::PercentChange;
  c[2].load.blocks = {30, 30};
  c[3].name = "preload, z-score, rest blocks 30/30 s";
  c[3].load.activity.measure = ActivityMeasure::ZScore;
  c[3].load.blocks = {30, 30};
  c[4].name = "preload, clusters of 10 voxels or more";
  c[4].load.clusters.minVoxels = 10;
  return c;
}

}  // namespace

void runLargeBench(const BenchOptions& o) {
  nlohmann::json report;
  report["size"] = o.size;
  report["runs"] = o.runs;
  std::string table;
  for (const std::string& name : o.shapes) {
    const engine::DatasetShape shape = engine::largeShape(name);
    const std::string dir = o.dataDir + "/large-" + name;
    engine::LoadOptions base;
    base.anatPath = dir + "/anat.nii.gz";
    base.funcPath = dir + "/func.nii.gz";
    if (!io::fileExists(base.anatPath) || !io::fileExists(base.funcPath)) {
      std::fprintf(stderr, "bench: making the %s-shaped run in %s\n", name.c_str(), dir.c_str());
      Warnings w;
      engine::synthesizeDataset(shape, dir, 1, engine::kRealAnatomyPath, w);
    }
    const double rawMb = double(io::readNiftiInfo(base.funcPath).header.dataBytes) / 1e6;
    const Stats gunzip = measureGunzip(base, o.runs);
    char head[512];
    std::snprintf(head, sizeof head,
                  "\n### %s-shaped run: %lldx%lldx%lld x %lld float32, %.0f MB raw; gzip -dc of "
                  "the run and the anatomy %.2f s\n\n| load | first picture s | x gzip -dc | "
                  "loaded s | peak MB | x raw |\n|---|---|---|---|---|---|\n",
                  name.c_str(), (long long)shape.funcDims[0], (long long)shape.funcDims[1],
                  (long long)shape.funcDims[2], (long long)shape.timePoints, rawMb, gunzip.median);
    table += head;
    nlohmann::json shapeJson;
    shapeJson["raw_mb"] = rawMb;
    shapeJson["gzip_dc_s"] = gunzip.median;
    for (const LargeCondition& c : largeConditions(base)) {
      const InitResult r = measureInit(c.load, o);
      char line[256];
      std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f | %.0f | %.2f |\n", c.name,
                    r.readySeconds.median, r.readySeconds.median / gunzip.median, r.seconds.median,
                    r.readyPeakMb.median, r.readyPeakMb.median / rawMb);
      table += line;
      shapeJson["loads"].push_back(
          {{"load", c.name},
           {"first_picture_s", r.readySeconds.median},
           {"first_picture_spread", {r.readySeconds.min, r.readySeconds.max}},
           {"loaded_s", r.seconds.median},
           {"peak_mb", r.readyPeakMb.median},
           {"peak_over_raw", r.readyPeakMb.median / rawMb}});
      std::fflush(stdout);
    }
    // Frame rates of the preloaded run (structural still, combined playing every time point).
    const auto study = engine::Study::load(base);
    engine::AppearanceOptions appearance = paperAppearance();
    appearance.anatomyOpacity = o.anatomyOpacity;
    auto scene = study->makeScene(appearance, 0);
    Progress progress("bench " + name, 2 * std::int64_t{o.runs} * o.frames);
    std::int64_t done = 0;
    const FrameResult structural =
        measureFrames(*study, *scene, RenderMode::Structural, false, 1, false, o, progress, done);
    const FrameResult playing =
        measureFrames(*study, *scene, RenderMode::Combined, true, 1, false, o, progress, done);
    progress.finish();
    char foot[256];
    std::snprintf(foot, sizeof foot,
                  "\nPreloaded, %s, step 1: structural %.1f fps; combined, playing every time "
                  "point, %.1f fps (switch %.2f ms).\n",
                  o.size.c_str(), structural.fps.median, playing.fps.median, playing.switchMs);
    table += foot;
    shapeJson["fps"] = {{"structural", structural.fps.median},
                        {"combined_playback", playing.fps.median},
                        {"switch_ms", playing.switchMs}};
    report[name] = shapeJson;
  }
  if (o.json)
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("## boldray bench --large: %s, %d runs x %d frames, medians\n%s", o.size.c_str(),
                o.runs, o.frames, table.c_str());
}

}  // namespace boldray::cli
