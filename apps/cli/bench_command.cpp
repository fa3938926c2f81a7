// `boldray bench`: the paper's Tables 1–4 on synth datasets 1 and 2, made reproducible.
// Every figure is a median over runs, with its spread; conditions: docs/architecture.md.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench_measure.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/gl/gl_renderer.h"
#include "boldray/engine/backends.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/util/parallel.h"
#include "boldray/util/progress.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using engine::AppearanceOptions;
using engine::LoadOptions;
using engine::Study;

/// The paper's iPad Pro figures (Tables 1–4), for the table printed beside ours.
struct PaperFigures {
  double initSingle, initAll, memorySingleMb, memoryAllMb;
  // Table 2 (step 1, still): structural, functional single/all, combined single/all.
  double singleTexture[5], preload[5];
  double step2[5];     // Table 4, preload
  double rotating[5];  // Table 3, dataset 1 preload (0 = not measured)
};
const PaperFigures kPaper[2] = {
    {16.4,
     29.8,
     362,
     408,
     {17.908, 45.096, 4.723, 11.845, 4.699},
     {17.920, 51.787, 9.316, 11.972, 9.515},
     {41.20, 60.03, 9.64, 22.60, 9.45},
     {18.866, 47.854, 9.704, 11.016, 8.217}},
    {18.1,
     47.8,
     670,
     958,
     {17.952, 31.528, 1.983, 9.846, 1.979},
     {17.984, 37.345, 3.873, 11.705, 3.864},
     {41.04, 60.02, 3.81, 21.55, 3.87},
     {0, 0, 0, 0, 0}},
};

/// Table 1 of one dataset: on demand (one time point converted) and preloaded.
struct InitFigures {
  InitResult single, all;
  Stats gunzip;
};

/// `--init-only`: the time to the first picture against `gzip -dc` of the same files (#18's
/// disk-speed target), and the peak memory.
void printInit(const BenchOptions& o, const std::map<int, InitFigures>& init) {
  nlohmann::json report;
  std::string table =
      "| dataset | load | loaded s | first picture s | x gzip -dc | peak MB |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& [dataset, f] : init)
    for (const auto& [name, r] : {std::pair{"on demand", &f.single}, {"preload", &f.all}}) {
      const double ratio = r->readySeconds.median / f.gunzip.median;
      char line[256];
      std::snprintf(line, sizeof line,
                    "| %d | %s | %.2f | %.2f | %.2f (gzip -dc %.2f s) | %.0f |\n", dataset, name,
                    r->seconds.median, r->readySeconds.median, ratio, f.gunzip.median,
                    r->readyPeakMb.median);
      table += line;
      report["dataset" + std::to_string(dataset)][name] = {
          {"loaded_s", r->seconds.median},
          {"first_picture_s", r->readySeconds.median},
          {"first_picture_spread", {r->readySeconds.min, r->readySeconds.max}},
          {"gzip_dc_s", f.gunzip.median},
          {"x_gzip_dc", ratio},
          {"peak_mb", r->readyPeakMb.median}};
    }
  if (o.json)
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("## boldray bench --init-only: %d runs, medians, first picture at %s\n\n%s", o.runs,
                o.size.c_str(), table.c_str());
}

const char* kColumns[5] = {"structural", "functional single", "functional all", "combined single",
                           "combined all"};
const RenderMode kModes[5] = {RenderMode::Structural, RenderMode::Functional,
                              RenderMode::Functional, RenderMode::Combined, RenderMode::Combined};
const bool kPlayback[5] = {false, false, true, false, true};

/// A copy of `v` resampled to n³ voxels over the same world box (for the volume-size sweep).
Volume resampledCube(const Volume& v, std::int64_t n) {
  const std::array<std::int64_t, 3> dims{n, n, n};
  Volume out;
  out.grid = Grid::make(dims, fitWorldFromVoxel(dims, v.grid.dims, v.grid.worldFromVoxel));
  out.voxels.resize(static_cast<std::size_t>(n * n * n));
  std::size_t i = 0;
  for (std::int64_t z = 0; z < n; ++z)
    for (std::int64_t y = 0; y < n; ++y)
      for (std::int64_t x = 0; x < n; ++x) {
        const Vec3 posWorld = out.grid.worldFromVoxel.transformPoint(
            {static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)});
        double value = 0;
        sampleTrilinear(v, v.grid.voxelFromWorld.transformPoint(posWorld), value);
        out.voxels[i++] = static_cast<float>(value);
      }
  return out;
}

/// `anatomy` resampled to an n³ cube over its box as a study of its own: an int16 NIfTI in
/// memory, loaded as its file would be (bricked, with its own cells), so the loaded study is
/// never changed under its scenes.
std::unique_ptr<Study> cubeStudy(const Volume& anatomy, std::int64_t n) {
  const Volume cube = resampledCube(anatomy, n);
  auto voxels = std::make_shared<std::vector<std::int16_t>>(cube.voxels.size());
  for (std::size_t i = 0; i < cube.voxels.size(); ++i)
    (*voxels)[i] =
        static_cast<std::int16_t>(std::clamp(std::lround(cube.voxels[i]), -32768L, 32767L));
  io::NiftiWriteSpec spec;
  spec.dims = {n, n, n};
  spec.datatype = io::DataType::Int16;
  spec.worldFromVoxel = cube.grid.worldFromVoxel;
  spec.qformCode = 0;
  spec.sformCode = 2;
  auto image = std::make_shared<io::NiftiMemoryImage>();
  image->name = "<anatomy resampled to " + std::to_string(n) + "^3>";
  image->header = io::encodeNifti(spec, {});  // the header and its extension flag
  image->voxels = {reinterpret_cast<const std::uint8_t*>(voxels->data()),
                   voxels->size() * sizeof(std::int16_t)};
  image->owner = voxels;
  LoadOptions load;
  load.anatPath = image->name;
  load.anatMemory = image;
  return Study::load(load);
}

/// fps against image size, structural volume size and run length (dataset 1, preload).
void runScaling(const BenchOptions& o) {
  const auto study = Study::load(benchDataset(o, 1));
  AppearanceOptions appearance = paperAppearance();
  appearance.anatomyOpacity = o.anatomyOpacity;
  auto scene = study->makeScene(appearance, 0);
  BenchOptions q = o;
  q.runs = std::max(1, o.runs);
  // Every frame of every condition counts once: 3 image sizes × 2, 2 thread counts × 2, 4 anatomy
  // sizes, 4 cycles.
  Progress progress("bench scaling", std::int64_t{3 * 2 + 2 * 2 + 4 + 4} * q.runs * q.frames);
  std::int64_t done = 0;
  nlohmann::json report;
  std::string table =
      "\n### Scaling (dataset 1, preload, step 1)\n\n| what | fps | samples/frame | samples/s "
      "|\n|---|---|---|---|\n";
  auto line = [&](const std::string& what, const FrameResult& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %s | %.1f | %.2fM | %.0fM |\n", what.c_str(), r.fps.median,
                  r.samplesPerFrame / 1e6, r.samplesPerFrame * r.fps.median / 1e6);
    table += buf;
    report.push_back(
        {{"what", what}, {"fps", r.fps.median}, {"samples_per_frame", r.samplesPerFrame}});
  };
  for (const char* size : {"256x256", "512x512", "1024x1024"}) {
    q.size = size;
    line(std::string("image ") + size + ", structural",
         measureFrames(*study, *scene, RenderMode::Structural, false, 1, false, q, progress, done));
    line(std::string("image ") + size + ", combined all",
         measureFrames(*study, *scene, RenderMode::Combined, true, 1, false, q, progress, done));
  }
  q.size = o.size;
  for (int threads : {1, 2}) {  // cores used: the tiles run on that many threads
    for (RenderMode mode : {RenderMode::Structural, RenderMode::Combined}) {
      FrameResult r;
      parallel::withThreads(threads, [&] {
        r = measureFrames(*study, *scene, mode, mode == RenderMode::Combined, 1, false, q, progress,
                          done);
      });
      line(std::to_string(threads) + (threads == 1 ? " thread, " : " threads, ") +
               (mode == RenderMode::Structural ? "structural " : "combined all ") + o.size,
           r);
    }
  }
  for (std::int64_t n : {128, 256, 384, 512}) {
    const auto cubed = cubeStudy(study->anatomy(), n);
    auto cube = cubed->makeScene(appearance, 0);
    line("anatomy " + std::to_string(n) + "^3, structural " + o.size,
         measureFrames(*cubed, *cube, RenderMode::Structural, false, 1, false, q, progress, done));
  }
  for (std::int64_t cycle : {2, 16, 64, 126})
    line("playback over " + std::to_string(cycle) + " time points, combined " + o.size,
         measureFrames(*study, *scene, RenderMode::Combined, true, 1, false, q, progress, done,
                       cycle));
  progress.finish();
  if (o.json)
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("%s", table.c_str());
}

/// One row of a frame-rate table: ours, and the paper's in parentheses where it has one.
std::string tableRow(const std::string& label, const double ours[5], const double paper[5]) {
  std::string text = "| " + label;
  for (int c = 0; c < 5; ++c) {
    char cell[64];
    if (std::isnan(ours[c]))
      std::snprintf(cell, sizeof cell, " | -");
    else if (paper && paper[c] > 0)
      std::snprintf(cell, sizeof cell, " | %.1f (%.1f)", ours[c], paper[c]);
    else
      std::snprintf(cell, sizeof cell, " | %.1f", ours[c]);
    text += cell;
  }
  return text + " |\n";
}

/// Table 1 for every dataset: init time and memory, one time point converted (on demand) vs
/// all (preload), and gzip -dc of the same files.
std::map<int, InitFigures> measureInitTable(const BenchOptions& o) {
  std::map<int, InitFigures> init;
  for (int dataset : o.datasets) benchDataset(o, dataset);  // every dataset made first
  for (int dataset : o.datasets) {
    const LoadOptions load = benchDataset(o, dataset);
    LoadOptions single = load, all = load;
    single.storage = TimePointStorage::OnDemand;
    all.storage = TimePointStorage::Preload;
    InitFigures& f = init[dataset];
    if (!o.framesOnly && !o.structuralOnly) {
      f.single = measureInit(single, o);
      f.all = measureInit(all, o);
      f.gunzip = measureGunzip(load, o.runs);
    }
  }
  return init;
}

nlohmann::json initJson(const InitFigures& f) {
  const auto& [single, all, gunzip] = f;
  return {{"init_s",
           {{"single", single.seconds.median},
            {"all", all.seconds.median},
            {"single_spread", {single.seconds.min, single.seconds.max}},
            {"all_spread", {all.seconds.min, all.seconds.max}},
            {"gzip_dc", gunzip.median},
            {"single_first_frame", single.readySeconds.median},
            {"all_first_frame", all.readySeconds.median}}},
          {"peak_memory_mb",
           {{"single", single.peakMb.median},
            {"all", all.peakMb.median},
            {"single_first_frame", single.readyPeakMb.median},
            {"all_first_frame", all.readyPeakMb.median}}}};
}

/// Tables 2–4 of one dataset: frame rates per column, storage, step and variant.
struct DatasetFrames {
  // NaN: not measured in this run (e.g. --structural-only), printed as "-".
  double singleFps[5], preloadFps[5], step2Fps[5], rotatingFps[5], differenceFps[5],
      perSampleFps[5], incrementalFps[5];
  nlohmann::json conditions = nlohmann::json::array();
  double switchMs[5] = {0, 0, 0, 0, 0}, textureMb = 0;
  // Samples a frame, preload step 1 with and without the incremental path (playback columns).
  double preloadSamples[5] = {0, 0, 0, 0, 0}, incrementalSamples[5] = {0, 0, 0, 0, 0};

  DatasetFrames() {
    for (double* t : {singleFps, preloadFps, step2Fps, rotatingFps, differenceFps, perSampleFps,
                      incrementalFps})
      std::fill(t, t + 5, std::nan(""));
  }
};

/// One variant of a pass: its step, camera and activity path, and the row it fills.
struct Variant {
  double step;
  bool rotating;
  double* out;
  bool activityPerSample = false;  ///< trilinear(current) − trilinear(baseline)
  bool incremental = false;        ///< playback re-casts only what activity reaches
};

/// The variants of pass 0 (on demand), 1 (preload) and 2 (preload with difference volumes).
std::vector<Variant> passVariants(const BenchOptions& o, int pass, int dataset, DatasetFrames& f) {
  if (o.structuralOnly)
    return pass == 1 ? std::vector<Variant>{{1.0, false, f.preloadFps}} : std::vector<Variant>{};
  if (pass == 0) return {{1.0, false, f.singleFps}};
  if (pass == 2) return {{1.0, false, f.differenceFps}};
  std::vector<Variant> variants = {{1.0, false, f.preloadFps},
                                   {2.0, false, f.step2Fps},
                                   {1.0, false, f.perSampleFps, true},
                                   {1.0, false, f.incrementalFps, false, true}};
  if (dataset == 1) variants.push_back({1.0, true, f.rotatingFps});
  return variants;
}

DatasetFrames measureDatasetFrames(const BenchOptions& o, int dataset, const LoadOptions& load) {
  DatasetFrames f;
  const int conditions = o.structuralOnly ? 1 : 5 * 4 + 4 + 2 + (dataset == 1 ? 5 : 0);
  Progress progress("bench dataset " + std::to_string(dataset),
                    static_cast<std::int64_t>(conditions) * (o.runs * o.frames));
  std::int64_t done = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const std::vector<Variant> variants = passVariants(o, pass, dataset, f);
    if (variants.empty()) continue;
    const TimePointStorage storage =
        pass == 0 ? TimePointStorage::OnDemand : TimePointStorage::Preload;
    LoadOptions opts = load;
    opts.storage = storage;
    opts.differenceVolumes = pass == 2;
    const auto study = Study::load(opts);
    AppearanceOptions appearance = paperAppearance();
    appearance.anatomyOpacity = o.anatomyOpacity;
    appearance.window = o.window;
    auto scene = study->makeScene(appearance, 0);
    for (const Variant& v : variants)
      for (int c = 0; c < (o.structuralOnly ? 1 : 5); ++c) {
        if (v.activityPerSample && kModes[c] == RenderMode::Structural) continue;  // no activity
        if (v.incremental && !kPlayback[c]) continue;  // only playback has frames to reuse
        if (o.renderer != "fast" && (v.activityPerSample || v.incremental)) continue;
        const FrameResult r =
            measureFrames(*study, *scene, kModes[c], kPlayback[c], v.step, v.rotating, o, progress,
                          done, 0, v.activityPerSample, v.incremental);
        v.out[c] = r.fps.median;
        if (v.out == f.preloadFps) f.preloadSamples[c] = r.samplesPerFrame;
        if (v.out == f.incrementalFps) f.incrementalSamples[c] = r.samplesPerFrame;
        f.conditions.push_back(
            {{"column", kColumns[c]},
             {"storage", storage == TimePointStorage::Preload ? "preload" : "ondemand"},
             {"difference_volumes", pass == 2},
             {"activity_per_sample", v.activityPerSample},
             {"incremental", v.incremental},
             {"step", v.step},
             {"rotating", v.rotating},
             {"fps", r.fps.median},
             {"fps_spread", {r.fps.min, r.fps.max}},
             {"samples_per_frame", r.samplesPerFrame},
             {"samples_per_second", r.samplesPerFrame * r.fps.median},
             {"switch_ms", r.switchMs},
             {"gpu_texture_mb", r.textureMb}});
        if (kPlayback[c]) f.switchMs[c] = r.switchMs;
        f.textureMb = std::max(f.textureMb, r.textureMb);
      }
  }
  progress.finish();
  return f;
}

/// The dataset's section of the printed report: Table 1's line, Tables 2–4, the switch times.
std::string datasetTable(const BenchOptions& o, int dataset, const InitFigures& init,
                         const DatasetFrames& f) {
  const PaperFigures& paper = kPaper[dataset - 1];
  const auto& [single, all, gunzip] = init;
  char head[512];
  std::snprintf(head, sizeof head,
                "\n### Dataset %d (paper's iPad Pro in parentheses)\n\n"
                "Init: %.2f s single, %.2f s all time points (%.1f, %.1f); gzip -dc of the same "
                "files %.2f s. Peak memory: %.0f MB single, %.0f MB all (%.0f, %.0f). With the "
                "first frame drawn: %.2f s, %.2f s; %.0f MB, %.0f MB.\n\n"
                "| fps at %s | structural | functional single | functional all | combined "
                "single | combined all |\n|---|---|---|---|---|---|\n",
                dataset, single.seconds.median, all.seconds.median, paper.initSingle, paper.initAll,
                gunzip.median, single.peakMb.median, all.peakMb.median, paper.memorySingleMb,
                paper.memoryAllMb, single.readySeconds.median, all.readySeconds.median,
                single.readyPeakMb.median, all.readyPeakMb.median, o.size.c_str());
  std::string table = head;
  table += tableRow("on demand, step 1", f.singleFps, paper.singleTexture);
  table += tableRow("preload, step 1", f.preloadFps, paper.preload);
  table += tableRow("preload, step 2", f.step2Fps, paper.step2);
  table += tableRow("preload + difference volumes, step 1", f.differenceFps, nullptr);
  table += tableRow("preload, activity per sample, step 1", f.perSampleFps, nullptr);
  table += tableRow("preload, playback, still camera, incremental", f.incrementalFps, nullptr);
  if (dataset == 1) table += tableRow("preload, step 1, rotating", f.rotatingFps, paper.rotating);
  char foot[384];
  std::snprintf(
      foot, sizeof foot,
      "\nTime-point switch (preload, median): %.3f ms functional, %.3f ms combined.%s\n",
      f.switchMs[2], f.switchMs[4],
      f.textureMb > 0
          ? (" GPU textures: up to " + std::to_string(int(f.textureMb + 0.5)) + " MB.").c_str()
          : "");
  table += foot;
  if (f.preloadSamples[2] > 0 && f.preloadSamples[4] > 0 && f.incrementalSamples[2] > 0 &&
      f.incrementalSamples[4] > 0) {
    // What the incremental path had left to cast: activity that changes between time points
    // along most rays leaves little to reuse.
    std::snprintf(foot, sizeof foot,
                  "Incremental playback cast %.0f %% (functional) and %.0f %% (combined) of a "
                  "full frame's samples.\n",
                  100 * f.incrementalSamples[2] / f.preloadSamples[2],
                  100 * f.incrementalSamples[4] / f.preloadSamples[4]);
    table += foot;
  }
  return table;
}

void runBench(const BenchOptions& o) {
  if (o.scaling) return runScaling(o);
  if (o.ceiling) return runCeiling(o);
  if (o.layers) return runLayersBench(o);
  if (o.live) return runLiveBench(o);
  if (o.large) return runLargeBench(o);
  if (o.batchSubjects > 0) return runBatchBench(o, o.batchSubjects);
  const auto [width, height] = engine::parseSize(o.size);
  nlohmann::json report;
  report["size"] = o.size;
  report["layout"] = o.layout;
  report["anatomy_opacity"] = o.anatomyOpacity;
  report["pixels"] = width * height;
  report["runs"] = o.runs;
  report["frames_per_run"] = o.frames;
  report["simd_target"] = cpu::FastRenderer::simdTarget();
  report["renderer"] = o.renderer;
  report["threads"] = static_cast<int>(std::thread::hardware_concurrency());

  // Table 1 first, before any frames, so that the children forked for it start from a small
  // parent, not from what earlier conditions left resident.
  const std::map<int, InitFigures> init = measureInitTable(o);
  if (o.initOnly) return printInit(o, init);
  // Only now a GL context in this process: the init children above are forked from it, and a
  // driver's threads do not survive a fork (the child hangs in EGL).
  std::string gpuLine;
  if (o.renderer == "gpu") {
    gpuLine = gl::headlessGlInfo().summary();
    report["gl"] = gpuLine;
    gpuLine = "; GL " + gpuLine + ", frames finished on the GPU, not read back";
  }

  std::string table;
  for (int dataset : o.datasets) {
    const LoadOptions load = benchDataset(o, dataset);
    const DatasetFrames frames = measureDatasetFrames(o, dataset, load);
    nlohmann::json d = initJson(init.at(dataset));
    d["conditions"] = frames.conditions;
    table += datasetTable(o, dataset, init.at(dataset), frames);
    if (!o.structuralOnly) {  // the viewer's cluster panel, per threshold or time-point change
      const Stats clusters = measureClusterTable(load, 11);
      d["cluster_table_ms"] = {{"median", clusters.median},
                               {"spread", {clusters.min, clusters.max}}};
      char line[256];
      std::snprintf(line, sizeof line,
                    "Cluster table (the data's thresholds, AAL labels): %.1f ms median (%.1f-%.1f) "
                    "over 11 time points.\n",
                    clusters.median, clusters.min, clusters.max);
      table += line;
    }
    report["dataset" + std::to_string(dataset)] = d;
  }
  if (o.json) {
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    std::printf(
        "## boldray bench: %s, %d runs x %d frames, median fps (%s renderer; SIMD %s%s)\n%s",
        o.size.c_str(), o.runs, o.frames, o.renderer.c_str(), cpu::FastRenderer::simdTarget(),
        gpuLine.c_str(), table.c_str());
  }
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Reproduce the paper's Tables 1-4 (init, memory, fps) on synth datasets");
  cmd->add_option("--data", o->dataDir,
                  "Folder of datasetN/{anat,func}.nii.gz (made when missing)");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT");
  cmd->add_option("--runs", o->runs, "Runs per condition")->check(CLI::Range(1, 100));
  cmd->add_option("--frames", o->frames, "Frames per run")->check(CLI::Range(1, 100000));
  cmd->add_option("--dataset", o->datasets, "Datasets to run (1, 2 or both)")
      ->check(CLI::IsMember({1, 2}));
  cmd->add_flag("--json", o->json, "Print JSON instead of the markdown table");
  cmd->add_option("--layout", o->layout, "Anatomy memory layout: bricked (default) or linear")
      ->check(CLI::IsMember({"bricked", "linear"}));
  cmd->add_option("--opacity", o->anatomyOpacity,
                  "Anatomy peak opacity per voxel step (the render default)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--renderer", o->renderer, "Backend: fast (default) or gpu")
      ->check(CLI::IsMember({"fast", "gpu"}));
  cmd->add_flag("--frames-only", o->framesOnly, "Skip the init and memory measurements");
  cmd->add_flag("--init-only", o->initOnly,
                "Only the init and memory measurements (Table 1), against gzip -dc");
  cmd->add_flag(
      "--structural-only", o->structuralOnly,
      "Only structural, preload, step 1, still (for peer comparisons; implies --frames-only)");
  cmd->add_flag("--scaling", o->scaling,
                "fps vs image size (256-1024), anatomy size (128^3-512^3) and run length");
  cmd->add_flag("--layers", o->layers,
                "A combined frame with 0, 1, 2, 4 and 8 overlay layers (and the AAL outline), and "
                "with show-through, against none");
  cmd->add_flag("--live", o->live,
                "A live run's latency: from a volume's file complete to its picture (realigned, "
                "the model updated, a combined frame drawn), median and worst, on a 64x64x40 "
                "and a 97x115x97 run");
  cmd->add_flag("--ceiling", o->ceiling,
                "Kernel samples/s against its packet ceiling (nothing skipped or terminated), "
                "3 views, 1 and 2 threads");
  cmd->add_flag(
      "--large", o->large,
      "Real-size runs instead (--shapes, default fmriprep hcp): first picture vs gzip -dc, "
      "peak memory vs the raw run, fps");
  cmd->add_option("--loads", o->loadsMatching,
                  "Loads of --large: only those whose name holds this text (such as GLM)");
  cmd->add_option("--shapes", o->shapes, "Runs of --large: fmriprep, hcp")
      ->check(CLI::IsMember(engine::largeShapeNames()));
  cmd->add_option("--datatypes", o->datatypes,
                  "Voxel types of the --large runs: float32 (default), int16, float64")
      ->check(CLI::IsMember(engine::largeDatatypeNames()))
      ->delimiter(',');
  cmd->add_option("--window", o->window, "Anatomy window MIN,MAX (default: as render)")
      ->delimiter(',');
  cmd->add_option("--batch", o->batchSubjects,
                  "Runs per minute of `boldray batch` over a synthetic BIDS dataset of N subjects, "
                  "in one process and under mpirun -n 2 and -n 3 (default there: --runs 3, "
                  "--size 256x256)")
      ->check(CLI::Range(1, 999));
  cmd->callback([o, cmd] {
    if (o->batchSubjects > 0) {
      if (!cmd->count("--runs")) o->runs = 3;
      if (!cmd->count("--size")) o->size = "256x256";
    }
    runBench(*o);
  });
}

}  // namespace boldray::cli
