#include "bench_measure.h"

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/gl/gl_renderer.h"
#include "boldray/engine/backends.h"
#include "boldray/engine/clusters.h"
#include "boldray/engine/synth.h"
#include "boldray/io/file_bytes.h"

namespace boldray::cli {

using engine::AppearanceOptions;
using engine::LoadOptions;
using engine::SceneResources;
using engine::Study;
using engine::View;
using engine::ViewOptions;

/// The paper's activation display: one red map over |activity| (the bench reproduces its
/// tables, so it renders what the paper rendered).
AppearanceOptions paperAppearance() {
  AppearanceOptions a;
  a.functionalColormap = "red";
  a.negativeColormap = "none";
  return a;
}

/// The bench's backend, with the fast renderer's variants set: on the GPU those rows (its
/// layout, activity per sample, incremental playback) do not apply and are left out.
std::unique_ptr<Renderer> benchRenderer(const BenchOptions& o, bool activityPerSample,
                                        bool incremental) {
  std::unique_ptr<Renderer> renderer = engine::makeRenderer(o.renderer);
  if (auto* fast = dynamic_cast<cpu::FastRenderer*>(renderer.get())) {
    fast->setBrickedLayout(o.layout == "bricked");
    fast->setActivityPerSample(activityPerSample);
    // The paper's conditions cast every pixel of every frame; the incremental row says what
    // re-casting only the tiles activity reaches buys for playback with a still camera.
    fast->setIncrementalPlayback(incremental);
  }
  return renderer;
}

namespace {

/// One frame as the front end would show it: the CPU renderers into a Frame; the GPU into its
/// own framebuffer, finished but not read back (a window presents it where it is).
void drawFrame(Renderer& renderer, const View& view, Frame& frame) {
  if (auto* gpu = dynamic_cast<gl::GlRenderer*>(&renderer))
    gpu->renderOffscreen(view.camera, view.params, frame.width, frame.height);
  else
    renderer.render(view.camera, view.params, frame);
}

/// GPU: the part of a time-point switch done at the next frame (binding or streaming its
/// texture); 0 for the CPU renderers, which do theirs in setScene or in the frame itself.
double switchPrepareMs(const Renderer& renderer) {
  const auto* gpu = dynamic_cast<const gl::GlRenderer*>(&renderer);
  return gpu ? gpu->lastFramePrepareMs() : 0;
}

/// Samples the fast renderer evaluated in its last frame (0 for a backend that does not count).
double lastSamples(const Renderer& renderer) {
  const auto* fast = dynamic_cast<const cpu::FastRenderer*>(&renderer);
  return fast ? static_cast<double>(fast->lastFrameSamples()) : 0;
}

}  // namespace

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

/// The bench's view: its image size, the render defaults otherwise.
LoadOptions benchDataset(const BenchOptions& o, int dataset) {
  const std::string dir = o.dataDir + "/dataset" + std::to_string(dataset);
  LoadOptions load;
  load.anatPath = dir + "/anat.nii.gz";
  load.funcPath = dir + "/func.nii.gz";
  if (!io::fileExists(load.anatPath) || !io::fileExists(load.funcPath)) {
    Warnings w;
    std::fprintf(stderr, "bench: making dataset %d in %s\n", dataset, dir.c_str());
    engine::synthesizeDataset(dataset, dir, 1, engine::kRealAnatomyPath, w);
  }
  return load;
}

ViewOptions benchView(const BenchOptions& o) {
  ViewOptions v;
  std::tie(v.width, v.height) = engine::parseSize(o.size);
  return v;
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

namespace {

/// Peak resident memory of this process, MB (VmHWM).
double peakResidentMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

}  // namespace

/// Init time and peak memory of loading a dataset and of drawing its first frame, in a fresh
/// child process each run, so that the peak belongs to that load alone.
InitResult measureInit(const LoadOptions& load, const BenchOptions& o) {
  std::vector<double> times, memory, readyTimes, readyMemory;
  for (int r = 0; r < o.runs; ++r) {
    int fds[2];
    if (pipe(fds) != 0) throw Error("bench: pipe failed");
    const pid_t pid = fork();
    if (pid == 0) {
      close(fds[0]);
      double out[4] = {-1, -1, -1, -1};
      std::string error;
      try {
        // The child starts with the parent's resident pages, freed ones included (earlier
        // conditions' memory kept by malloc's per-thread arenas): give those back and reset the
        // peak, so that it is this load's alone.
        malloc_trim(0);
        std::ofstream("/proc/self/clear_refs") << "5";
        const auto start = Clock::now();
        const auto study = Study::load(load);
        out[0] = seconds(start, Clock::now());
        out[1] = peakResidentMb();
        AppearanceOptions appearance = paperAppearance();
        appearance.anatomyOpacity = o.anatomyOpacity;
        const auto scene = study->makeScene(appearance, 0);
        const auto renderer = benchRenderer(o);
        const View view =
            engine::makeView(benchView(o), *study, scene->scene, RenderMode::Combined);
        Frame frame(view.width, view.height);
        renderer->renderScene(scene->scene, view.camera, view.params, frame);
        out[2] = seconds(start, Clock::now());
        out[3] = peakResidentMb();
      } catch (const std::exception& e) {
        error = e.what();
      }
      // The figures, then the child's error (if any) as text.
      if (write(fds[1], out, sizeof out) != sizeof out) _exit(1);
      if (!error.empty() && write(fds[1], error.data(), error.size()) < 0) _exit(1);
      _exit(0);
    }
    close(fds[1]);
    double in[4] = {-1, -1, -1, -1};
    const bool got = read(fds[0], in, sizeof in) == sizeof in;
    std::string childError;
    char buffer[512];
    for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;)
      childError.append(buffer, static_cast<std::size_t>(n));
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got || in[2] < 0)
      throw Error(
          "bench: loading " + load.funcPath + " failed in the child: " +
          (childError.empty() ? "it exited with status " + std::to_string(status) : childError));
    times.push_back(in[0]);
    memory.push_back(in[1]);
    readyTimes.push_back(in[2]);
    readyMemory.push_back(in[3]);
  }
  return {stats(times), stats(memory), stats(readyTimes), stats(readyMemory)};
}

/// `gzip -dc` of the dataset's files, the decompression floor for init.
Stats measureClusterTable(const LoadOptions& load, int updates) {
  LoadOptions preload = load;
  preload.storage = TimePointStorage::Preload;
  const auto study = Study::load(preload);
  const auto scene = study->makeScene({}, 0);
  std::optional<LabelAtlas> atlas;
  Warnings warnings;
  for (const engine::InstalledAtlas& a : engine::installedAtlases())
    if (a.name == "aal") atlas = engine::loadAtlas(a.name, "", warnings);
  std::vector<double> times;
  for (int u = 0; u < updates; ++u) {
    const double t = double((u * 7) % study->timePoints());
    const auto start = Clock::now();
    const engine::ClusterTable table =
        engine::clusterTable(*study, *scene, t, atlas ? &*atlas : nullptr);
    times.push_back(1e3 * seconds(start, Clock::now()));
  }
  return stats(times);
}

Stats measureGunzip(const LoadOptions& load, int runs) {
  std::vector<double> times;
  const std::string cmd = "gzip -dc '" + load.anatPath + "' '" + load.funcPath + "' > /dev/null";
  for (int r = 0; r < runs; ++r) {
    const auto start = Clock::now();
    if (std::system(cmd.c_str()) != 0) throw Error("bench: gzip -dc failed");
    times.push_back(seconds(start, Clock::now()));
  }
  return stats(times);
}

FrameResult measureFrames(Study& study, SceneResources& scene, RenderMode mode, bool playback,
                          double step, bool rotating, const BenchOptions& o, Progress& progress,
                          std::int64_t& progressDone, std::int64_t cycle, bool activityPerSample,
                          bool incremental) {
  const auto renderer = benchRenderer(o, activityPerSample, incremental);
  ViewOptions viewOptions = benchView(o);
  viewOptions.zoom = 1;  // the default framing fits the brain
  viewOptions.elevationDeg = 20;
  viewOptions.stepVoxels = step;
  View view = engine::makeView(viewOptions, study, scene.scene, mode);
  Frame frame(view.width, view.height);
  const bool run = study.hasFunctional();  // the anatomy-size rows load an anatomy alone
  const std::int64_t n = cycle > 0 ? cycle : study.timePoints();
  const std::int64_t still =
      cycle > 0 || !run ? 0 : study.mostActiveTimePoint(scene.scene.functional.threshold);
  if (run) study.setTimePoint(scene, static_cast<double>(still));
  renderer->setScene(scene.scene, SceneChange::All);
  drawFrame(*renderer, view, frame);  // warm-up: caches, pages, textures
  std::vector<double> fps, samples, switches;
  for (int r = 0; r < o.runs; ++r) {
    std::int64_t t = still;
    const auto start = Clock::now();
    for (int f = 0; f < o.frames; ++f) {
      if (playback) {
        t = (t + 1) % n;
        const auto s0 = Clock::now();
        study.setTimePoint(scene, static_cast<double>(t));
        renderer->setScene(scene.scene, SceneChange::TimePoint);
        switches.push_back(1e3 * seconds(s0, Clock::now()));
      }
      if (rotating) view.camera.azimuthDeg = 36.0 * seconds(start, Clock::now());  // 1 turn / 10 s
      drawFrame(*renderer, view, frame);
      if (playback) switches.back() += switchPrepareMs(*renderer);
      samples.push_back(lastSamples(*renderer));
      progress.update(++progressDone);
    }
    fps.push_back(o.frames / seconds(start, Clock::now()));
  }
  FrameResult result;
  result.fps = stats(fps);
  result.samplesPerFrame = stats(samples).median;
  if (!switches.empty()) result.switchMs = stats(switches).median;
  if (const auto* gpu = dynamic_cast<const gl::GlRenderer*>(renderer.get()))
    result.textureMb = double(gpu->textureBytes()) / 1e6;
  return result;
}

}  // namespace boldray::cli
