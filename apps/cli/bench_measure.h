#pragma once
// `boldray bench`'s measurements, shared by the paper's tables (bench_command.cpp) and the
// real-size scenario (bench_large.cpp): init and peak memory in fresh child processes, `gzip -dc`
// of the same files, and frame rates. Every figure is a median over runs, with its spread.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "boldray/engine/study.h"
#include "boldray/engine/view.h"
#include "boldray/render/renderer.h"
#include "boldray/util/progress.h"

namespace boldray::cli {

struct BenchOptions {
  std::string dataDir = "out/data";
  std::string size = "512x512";
  int runs = 5;
  int frames = 100;
  std::vector<int> datasets{1, 2};
  bool json = false;
  std::string layout = "bricked";
  double anatomyOpacity = engine::AppearanceOptions{}.anatomyOpacity;
  bool framesOnly = false;
  bool initOnly = false;        ///< only Table 1 (init and memory), against gzip -dc
  bool structuralOnly = false;  ///< one condition: structural, preload, step 1, still
  bool scaling = false;         ///< the scaling sweeps instead of the paper's tables
  bool large = false;           ///< the real-size scenario instead of the paper's tables
  bool ceiling = false;         ///< the kernel against its packet ceiling instead
  bool layers = false;          ///< what overlay layers and show-through cost a frame
  bool live = false;            ///< a live run's latency per volume
  int batchSubjects = 0;        ///< above 0: `batch` runs per minute over this many subjects
  std::vector<std::string> shapes{"fmriprep", "hcp"};  ///< its runs (engine::largeShape)
  std::vector<std::string> datatypes{"float32"};       ///< and their voxels' types
  std::string loadsMatching;  ///< --large: only the loads whose name holds this ("": all)
  std::optional<std::pair<double, double>> window;
  std::string renderer = "fast";  ///< fast or gpu (the reference is too slow to bench)
};

/// The paper's activation display: one red map over |activity| (the bench reproduces its
/// tables, so it renders what the paper rendered).
engine::AppearanceOptions paperAppearance();

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b);

struct Stats {
  double median = 0, min = 0, max = 0;
};
Stats stats(std::vector<double> v);

/// The bench's backend, with the fast renderer's variants set: on the GPU those rows (its
/// layout, activity per sample, incremental playback) do not apply and are left out.
std::unique_ptr<Renderer> benchRenderer(const BenchOptions& o, bool activityPerSample = false,
                                        bool incremental = false);
/// The bench's view: its image size, the render defaults otherwise.
engine::ViewOptions benchView(const BenchOptions& o);

struct InitResult {
  Stats seconds;  ///< loading: files read, activity and empty-space cells made
  Stats peakMb;   ///< at the end of loading
  /// Once the fast renderer has drawn a first combined frame at the bench's size: its tables,
  /// frame and per-frame buffers added (the paper's figures include its Metal textures). It
  /// samples the anatomy's bricks as loaded; only the linear layout makes a float copy.
  Stats readySeconds, readyPeakMb;
};
/// Init time and peak memory of loading a dataset and of drawing its first frame, in a fresh
/// child process each run, so that the peak belongs to that load alone.
InitResult measureInit(const engine::LoadOptions& load, const BenchOptions& o);
/// `gzip -dc` of the dataset's files, the decompression floor for init.
Stats measureGunzip(const engine::LoadOptions& load, int runs);

/// Milliseconds to make the cluster table (with AAL's labels when installed) of `updates`
/// different time points at the data's thresholds: what the viewer's panel pays per change.
Stats measureClusterTable(const engine::LoadOptions& load, int updates);

struct FrameResult {
  Stats fps;
  double samplesPerFrame = 0;
  double switchMs = 0;   // median time to switch the time point (all-time-points conditions)
  double textureMb = 0;  // GPU: texture memory held at the end
};
/// Frame rate of `mode` (playing every time point, or `cycle` of them, when `playback`).
FrameResult measureFrames(engine::Study& study, engine::SceneResources& scene, RenderMode mode,
                          bool playback, double step, bool rotating, const BenchOptions& o,
                          Progress& progress, std::int64_t& progressDone, std::int64_t cycle = 0,
                          bool activityPerSample = false, bool incremental = false);

/// Load options of synth dataset `dataset` (1, 2) under o.dataDir, made there first if missing.
engine::LoadOptions benchDataset(const BenchOptions& o, int dataset);

/// The real-size scenario (bench_large.cpp).
void runLargeBench(const BenchOptions& o);
/// The kernel against its packet ceiling (bench_ceiling.cpp).
void runCeiling(const BenchOptions& o);
/// `bench --layers`: a combined frame with 0–8 overlay layers and with show-through.
void runLayersBench(const BenchOptions& o);
/// `bench --live` (bench_live.cpp): a live run's latency, from a volume's file to its picture.
void runLiveBench(const BenchOptions& o);
/// `bench --batch`: runs per minute of `boldray batch` for 1, 2 and 3 ranks.
void runBatchBench(const BenchOptions& o, int subjects);

}  // namespace boldray::cli
