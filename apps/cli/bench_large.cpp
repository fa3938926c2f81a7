// `boldray bench --large`: real-size runs (an fMRIPrep-shaped and an HCP-shaped run over the
// same anatomy, made by `synth --shape`, float32 or `--datatypes`): time to the first picture
// against `gzip -dc` of the same files, and peak memory against the run's raw size, for every
// measure, preloaded and on demand; then frame rates.

#include <chrono>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>

#include "bench_measure.h"
#include "boldray/engine/session.h"
#include "boldray/engine/synth.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_reader.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct LargeCondition {
  std::string name;
  engine::LoadOptions load;
};

/// A model's inputs for a run of `timePoints` at `trSeconds` in `dir`, as a task run's would be:
/// events.tsv (two trial types, 12 s blocks every 30 s, alternating) and confounds.tsv (fMRIPrep's
/// six motion columns, small random motion).
void writeModelInputs(const std::string& dir, std::int64_t timePoints, double trSeconds) {
  std::string events = "onset\tduration\ttrial_type\n";
  int block = 0;
  for (double onset = 10; onset + 12 <= double(timePoints) * trSeconds; onset += 30, ++block)
    events += std::to_string(int(onset)) + "\t12\t" + (block % 2 ? "houses" : "faces") + "\n";
  io::writeFileAtomically(dir + "/events.tsv", events);
  std::string confounds = "trans_x\ttrans_y\ttrans_z\trot_x\trot_y\trot_z\n";
  std::uint64_t state = 12345;
  for (std::int64_t t = 0; t < timePoints; ++t)
    for (int c = 0; c < 6; ++c) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;  // an LCG: reproducible
      confounds += std::to_string(double(state >> 11) / double(1ull << 53) * 0.2 - 0.1) +
                   (c == 5 ? "\n" : "\t");
    }
  io::writeFileAtomically(dir + "/confounds.tsv", confounds);
}

/// Every measure, preloaded and on demand.
std::vector<LargeCondition> largeConditions(const engine::LoadOptions& base,
                                            const std::string& dir) {
  struct Measure {
    const char* name;
    std::function<void(engine::LoadOptions&)> set;
  };
  const Measure measures[] = {
      {"difference (the paper's)", [](engine::LoadOptions&) {}},
      {"percent change, rest blocks 30/30 s",
       [](engine::LoadOptions& l) {
         l.activity.measure = ActivityMeasure::PercentChange;
         l.blocks = {30, 30};
       }},
      {"z-score, rest blocks 30/30 s",
       [](engine::LoadOptions& l) {
         l.activity.measure = ActivityMeasure::ZScore;
         l.blocks = {30, 30};
       }},
      {"difference, Gaussian smoothing FWHM 3 volumes",
       [](engine::LoadOptions& l) {
         l.activity.smoothing = TemporalSmoothing::Gaussian;
         l.activity.smoothingWidth = 3;
       }},
      {"difference, clusters of 10 voxels or more",
       [](engine::LoadOptions& l) { l.clusters.minVoxels = 10; }},
      {"GLM: 2 trial types, cosine drift, 6 motion confounds, AR(1)",
       [dir](engine::LoadOptions& l) {
         l.glm = true;
         l.eventsPath = dir + "/events.tsv";
         l.model.confoundsPath = dir + "/confounds.tsv";
       }},
  };
  std::vector<LargeCondition> c;
  for (const TimePointStorage storage : {TimePointStorage::Preload, TimePointStorage::OnDemand})
    for (const Measure& m : measures) {
      LargeCondition condition{
          std::string(storage == TimePointStorage::Preload ? "preload, " : "on demand, ") + m.name,
          base};
      condition.load.storage = storage;
      m.set(condition.load);
      c.push_back(condition);
    }
  return c;
}

/// The model panel's redraw: another threshold or contrast of the kept fit (showModel), the
/// scene made again and a frame drawn, alternately, `runs` × 4 times; medians in ms.
nlohmann::json measureModelRedraw(const engine::LoadOptions& load, const BenchOptions& o,
                                  std::string& table) {
  auto study = std::shared_ptr<engine::Study>(engine::Study::load(load));
  engine::RenderSession session(study);
  const engine::ViewOptions view = benchView(o);
  const engine::AppearanceOptions appearance = paperAppearance();
  session.set(appearance, view);
  Frame frame;
  session.render(frame);
  std::vector<double> model, total;
  for (int i = 0; i < 4 * o.runs; ++i) {
    engine::ModelShown shown = engine::modelShownOf(study->options());
    if (i % 2 == 0)
      shown.height.value = shown.height.value == 3.1 ? 3.6 : 3.1;
    else
      shown.contrast = shown.contrast == "faces-houses" ? "faces" : "faces-houses";
    const auto start = std::chrono::steady_clock::now();
    session.showModel(shown);
    session.set(appearance, view);
    const auto shownAt = std::chrono::steady_clock::now();
    session.render(frame);
    const auto end = std::chrono::steady_clock::now();
    model.push_back(std::chrono::duration<double, std::milli>(shownAt - start).count());
    total.push_back(std::chrono::duration<double, std::milli>(end - start).count());
  }
  const double modelMs = stats(model).median, totalMs = stats(total).median;
  char line[256];
  std::snprintf(line, sizeof line,
                "\nModel panel (preloaded GLM): another threshold or contrast of the kept fit, "
                "%.1f ms; with the frame at %s, %.1f ms.\n",
                modelMs, o.size.c_str(), totalMs);
  table += line;
  return {{"redraw_ms", modelMs}, {"redraw_with_frame_ms", totalMs}};
}

/// One run's table (and JSON): every condition, then the frame rates when `withFrames`.
nlohmann::json benchLargeRun(const BenchOptions& o, const std::string& name,
                             const std::string& datatype, bool withFrames, std::string& table) {
  const engine::DatasetShape shape = engine::largeShape(name, engine::largeDatatype(datatype));
  // float32, the pipelines' own, keeps the folder it always had.
  const std::string dir =
      o.dataDir + "/large-" + name + (datatype == "float32" ? "" : "-" + datatype);
  engine::LoadOptions base;
  base.anatPath = dir + "/anat.nii.gz";
  base.funcPath = dir + "/func.nii.gz";
  if (!io::fileExists(base.anatPath) || !io::fileExists(base.funcPath)) {
    std::fprintf(stderr, "bench: making the %s-shaped %s run in %s\n", name.c_str(),
                 datatype.c_str(), dir.c_str());
    Warnings w;
    engine::synthesizeDataset(shape, dir, 1, engine::kRealAnatomyPath, w);
  }
  const io::NiftiFileInfo info = io::readNiftiInfo(base.funcPath);
  const double rawMb = double(info.header.dataBytes) / 1e6;
  if (!io::fileExists(dir + "/events.tsv"))
    writeModelInputs(dir, shape.timePoints, shape.trSeconds);
  const Stats gunzip = measureGunzip(base, o.runs);
  char head[512];
  std::snprintf(head, sizeof head,
                "\n### %s-shaped run: %lldx%lldx%lld x %lld %s, %.0f MB raw; gzip -dc of the "
                "run and the anatomy %.2f s\n\n| load | first picture s | x gzip -dc | loaded s | "
                "peak MB | x raw |\n|---|---|---|---|---|---|\n",
                name.c_str(), (long long)shape.funcDims[0], (long long)shape.funcDims[1],
                (long long)shape.funcDims[2], (long long)shape.timePoints, datatype.c_str(), rawMb,
                gunzip.median);
  table += head;
  nlohmann::json runJson;
  runJson["datatype"] = datatype;
  runJson["raw_mb"] = rawMb;
  runJson["gzip_dc_s"] = gunzip.median;
  for (const LargeCondition& c : largeConditions(base, dir)) {
    if (c.name.find(o.loadsMatching) == std::string::npos) continue;
    const InitResult r = measureInit(c.load, o);
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f | %.0f | %.2f |\n", c.name.c_str(),
                  r.readySeconds.median, r.readySeconds.median / gunzip.median, r.seconds.median,
                  r.readyPeakMb.median, r.readyPeakMb.median / rawMb);
    table += line;
    runJson["loads"].push_back({{"load", c.name},
                                {"first_picture_s", r.readySeconds.median},
                                {"first_picture_spread", {r.readySeconds.min, r.readySeconds.max}},
                                {"x_gzip_dc", r.readySeconds.median / gunzip.median},
                                {"loaded_s", r.seconds.median},
                                {"peak_mb", r.readyPeakMb.median},
                                {"peak_over_raw", r.readyPeakMb.median / rawMb}});
    std::fprintf(stderr, "bench: %s %s, %s: %.2f s (%.2fx gzip -dc), %.0f MB\n", name.c_str(),
                 datatype.c_str(), c.name.c_str(), r.readySeconds.median,
                 r.readySeconds.median / gunzip.median, r.readyPeakMb.median);
  }
  for (const LargeCondition& c : largeConditions(base, dir))
    if (c.load.glm && c.load.storage == TimePointStorage::Preload &&
        c.name.find(o.loadsMatching) != std::string::npos)
      runJson["model_panel"] = measureModelRedraw(c.load, o, table);
  if (!withFrames) return runJson;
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
  runJson["fps"] = {{"structural", structural.fps.median},
                    {"combined_playback", playing.fps.median},
                    {"switch_ms", playing.switchMs}};
  return runJson;
}

}  // namespace

void runLargeBench(const BenchOptions& o) {
  nlohmann::json report;
  report["size"] = o.size;
  report["runs"] = o.runs;
  std::string table;
  for (const std::string& name : o.shapes)
    for (std::size_t d = 0; d < o.datatypes.size(); ++d)  // frame rates: of the first datatype
      report[name].push_back(benchLargeRun(o, name, o.datatypes[d], d == 0, table));
  if (o.json)
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("## boldray bench --large: %s, %d runs x %d frames, medians\n%s", o.size.c_str(),
                o.runs, o.frames, table.c_str());
}

}  // namespace boldray::cli
