#include "boldray/engine/study.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <tuple>

#include "boldray/backends/cpu/reference_stages.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/render/framing.h"
#include "boldray/volume/statistics.h"

namespace boldray::engine {
namespace {

/// World-space axis-aligned bounds of a grid's box.
std::pair<Vec3, Vec3> worldBounds(const Grid& g) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& c : g.cornersWorld())
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a]);
      hi[a] = std::max(hi[a], c[a]);
    }
  return {lo, hi};
}

/// A new name for a set of volumes (StudyData::generation): unique in the process.
std::uint64_t nextGeneration() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

/// Empty-space cells of every time point: of its activity as `makeActivity(t, scratch)` makes
/// it, or (null) of its current − baseline. On all cores, a scratch volume per thread.
std::vector<MacrocellGrid> cellsOfEveryTimePoint(
    const FunctionalSeries& f, const Volume& baseline,
    const std::function<void(std::int64_t, Volume&)>& makeActivity) {
  std::vector<MacrocellGrid> cells(static_cast<std::size_t>(f.timePoints()));
  parallel::PerThread<Volume> scratch;
  parallel::forEach(std::int64_t{0}, f.timePoints(), [&](std::int64_t t) {
    Volume& v = scratch.local();
    auto& out = cells[static_cast<std::size_t>(t)];
    if (makeActivity) {
      makeActivity(t, v);
      out = buildMacrocellGrid(v, kActivityCellVoxels);
    } else {
      f.convertInto(t, v);
      out = buildDifferenceMacrocellGrid(v, baseline, kActivityCellVoxels);
    }
  });
  return cells;
}

/// The cells of two grids' union of ranges: a bound for anything interpolated between them.
MacrocellGrid unionOfRanges(const MacrocellGrid& a, const MacrocellGrid& b) {
  MacrocellGrid u = a;
  std::vector<float> low(u.lowUnits.size()), high(low.size());
  for (std::size_t i = 0; i < low.size(); ++i) {
    low[i] = std::min(a.low(i), b.low(i));
    high[i] = std::max(a.high(i), b.high(i));
  }
  u.setRanges(low, high);
  return u;
}

void checkCancelled(const LoadControl& control) {
  if (control.cancelled && *control.cancelled && (*control.cancelled)())
    throw Cancelled("cancelled: the load was stopped");
}

/// Warns when the two volumes name different spaces or do not overlap.
void checkPlacement(const Grid& anat, const Grid& func, Warnings& warnings) {
  const bool bothPlaced =
      anat.source != TransformSource::Pixdim && func.source != TransformSource::Pixdim;
  if (bothPlaced && anat.transformCode != func.transformCode)
    warnings.push_back(
        "WARNING: the anatomy and functional transforms name different spaces (codes " +
        std::to_string(anat.transformCode) + " and " + std::to_string(func.transformCode) +
        "); the overlay is only right if both are in the same space");
  const auto [alo, ahi] = worldBounds(anat);
  const auto [flo, fhi] = worldBounds(func);
  bool overlap = true;
  for (int a = 0; a < 3; ++a) overlap = overlap && flo[a] < ahi[a] && alo[a] < fhi[a];
  if (!overlap)
    warnings.push_back(
        "WARNING: the functional volume does not overlap the anatomy in world space; nothing "
        "of it will show (try --align fit)");
}

/// A model's activity scale: no threshold of its own (the model chose the voxels), full colour
/// at the 99.95th percentile of the map's |% signal change|.
ActivityScale modelActivityScale(const ModelPicture& model) {
  ActivityScale scale;
  scale.threshold = 0;
  std::vector<float> shown;
  for (float v : model.map.voxels)
    if (v != 0) shown.push_back(std::abs(v));
  if (!shown.empty())
    scale.maxMagnitude = percentilesOfNonZero(shown, std::vector<double>{0.9995})[0];
  if (!(scale.maxMagnitude > 0)) scale.maxMagnitude = 1;
  return scale;
}

/// LoadOptions::glm: the run's model fitted and drawn; its activity is the cleaned run, around
/// a baseline of zero, shown at the model's voxels (so no threshold of its own: any value shows).
void fitModelOf(const LoadOptions& options, const LoadControl& control, StudyData& data) {
  if (!options.opacityMapPath.empty())
    throw Error("--opacity-from: --glm takes the opacity from its own z map");
  if (control.onProgress) control.onProgress(0.6, "functional: fitting the model");
  GlmResult fit = fitGlm(*data.functional, glmOptionsOf(options));
  data.warnings.insert(data.warnings.end(), fit.warnings.begin(), fit.warnings.end());
  const auto result = std::make_shared<const GlmResult>(std::move(fit));
  data.model = std::make_shared<const ModelPicture>(
      drawModel(result, result->contrasts.front(), options.model, options.clusters));
  data.baseline = data.model->map;
  std::fill(data.baseline.voxels.begin(), data.baseline.voxels.end(), 0.0f);
  data.activity = modelActivityScale(*data.model);
}

/// Baseline, activity volumes and scale of a loaded run, as `options` asks.
void computeActivityOf(const LoadOptions& options, const LoadControl& control, StudyData& data) {
  FunctionalSeries& f = *data.functional;
  if (options.glm) {
    fitModelOf(options, control, data);
    return;
  }
  if (f.timePoints() == 1) {
    // A 3D file is a statistical map (z or t, as FSL and SPM write them): its values are the
    // activity, against a baseline of zero.
    data.statisticalMap = true;
    data.baseline = f.volumeAt(0);
    std::fill(data.baseline.voxels.begin(), data.baseline.voxels.end(), 0.0f);
    data.differences = {f.volumeAt(0)};
    data.activity = statisticalMapScale(data.differences[0]);
    return;
  }
  ActivitySpec spec = options.activity;
  spec.baselineVolumes =
      std::clamp<int>(options.baselineVolumes, 1, static_cast<int>(f.timePoints()));
  if (!options.blocks.empty() || !options.eventsPath.empty()) {
    if (options.eventsPath.empty() && options.blocks.size() != 2 && options.blocks.size() != 3)
      throw Error("--blocks: give REST,TASK[,OFFSET] in seconds");
    spec.baseline = BaselineKind::RestBlocks;
    spec.rest =
        options.eventsPath.empty()
            ? restFromBlocks(f.timePoints(), f.repetitionTimeSeconds(), options.blocks[0],
                             options.blocks[1], options.blocks.size() > 2 ? options.blocks[2] : 0.0,
                             options.hrfLagSeconds)
            : restFromEventsTsv(options.eventsPath, f.timePoints(), f.repetitionTimeSeconds(),
                                options.hrfLagSeconds);
  }
  checkCancelled(control);
  if (control.onProgress) control.onProgress(0.7, "baseline and activity");
  const bool madeAtATime =
      !options.differenceVolumes && (!spec.isPaperDifference() || options.clusters.minVoxels > 1);
  if (madeAtATime) data.activitySource.emplace(f, spec);
  // The source's baseline mean is the run's own when nothing smooths it: not read again.
  std::optional<Volume> mean = madeAtATime ? data.activitySource->rawBaselineMean() : std::nullopt;
  data.baseline = mean ? std::move(*mean) : baselineVolume(f, spec);
  checkCancelled(control);
  if (options.differenceVolumes) {  // the paper's precomputed condition: held, every one
    data.differences = computeActivity(f, spec);
    data.activity = estimateActivityScale(data.differences, data.baseline);
  } else if (madeAtATime) {
    data.activity = estimateActivityScale(*data.activitySource, data.baseline);
  } else {
    data.activity = estimateActivityScale(f, data.baseline);
  }
}

}  // namespace

std::unique_ptr<Study> Study::load(const LoadOptions& options, const LoadControl& control) {
  // A bad_alloc says nothing a user can act on: say what was being made, and from which file.
  std::string doing = "reading the header of " + anatomySource(options).path;
  LoadControl tracked = control;
  tracked.onProgress = [&](double fraction, const char* what) {
    // The files the stage reads: the run, the anatomy, or both at once.
    const std::string stage = what;
    const bool anatomy = stage.find("anatomy") != std::string::npos;
    const bool run = stage.find("functional") != std::string::npos || !anatomy;
    doing = stage + " (" + (run ? functionalSource(options).path : "") +
            (run && anatomy ? ", " : "") + (anatomy ? anatomySource(options).path : "") + ")";
    if (control.onProgress) control.onProgress(fraction, what);
  };
  try {
    return loadTracked(options, tracked);
  } catch (const std::bad_alloc&) {
    throw Error("out of memory while " + doing +
                ": the data do not fit in this machine's memory (see --max-memory, --storage "
                "ondemand)");
  }
}

std::unique_ptr<Study> Study::loadTracked(const LoadOptions& options, const LoadControl& control) {
  std::unique_ptr<Study> study(new Study);
  study->options_ = options;
  StudyData& data = study->data_;
  data.generation = nextGeneration();
  const bool withRun = hasFunctionalInput(options);
  const io::NiftiSource anatomy = anatomySource(options);
  const auto stage = [&](double fraction, const char* what) {
    checkCancelled(control);
    if (control.onProgress) control.onProgress(fraction, what);
  };
  io::ReadOptions read;
  read.maxDataBytes =
      static_cast<std::int64_t>(options.maxMemoryGiB * double(std::int64_t{1} << 30));
  // The run and the anatomy are read at once, a core each (inflating is single-threaded). The
  // anatomy's header is checked first, so that a bad anatomy fails at once.
  io::readNiftiInfo(anatomy);
  stage(0, withRun ? "reading the functional run and the anatomy" : "reading the anatomy");
  Warnings runWarnings, anatomyWarnings;
  TimePointStorage storage = options.storage;
  if (withRun && storage == TimePointStorage::Preload && !options.funcMemory) {
    // A run too large to preload is held on demand, from its file (mapped or indexed).
    const io::NiftiFileInfo run = io::readNiftiInfo(functionalSource(options));
    if (run.header.dataBytes > read.maxDataBytes) {
      storage = TimePointStorage::OnDemand;
      runWarnings.push_back("WARNING: " + run.dataPath + " declares " +
                            std::to_string(run.header.dataBytes >> 20) +
                            " MB of voxels, more than --max-memory: held on demand instead of "
                            "preloaded");
    }
  }
  parallel::TaskGroup reading;
  if (withRun)
    reading.run([&] {
      data.functional =
          FunctionalSeries::load(functionalSource(options), storage, runWarnings, read);
      if (storage == TimePointStorage::OnDemand)
        data.functional->setCacheBytes(static_cast<std::int64_t>(options.cacheMb * 1e6));
      if (options.repetitionTimeSeconds) {
        data.functional->setRepetitionTimeSeconds(*options.repetitionTimeSeconds);
        // The header's TR was replaced: its warning (the header's "pixdim[4]" field) no
        // longer applies.
        std::erase_if(runWarnings, [](const std::string& w) {
          return w.find(": pixdim[4]: ") != std::string::npos;
        });
      }
    });
  try {
    // Held once, as the bricks the fast renderer samples (int16 where exact).
    data.anatomy = loadStructuralVolume(anatomy, anatomyWarnings, read, &data.anatomyHeader,
                                        VolumeStorage::Bricked);
  } catch (...) {
    reading.wait();  // the run's error, if it has one, is said first (as it was read first)
    throw;
  }
  reading.wait();
  for (const Warnings* w : {&runWarnings, &anatomyWarnings})
    data.warnings.insert(data.warnings.end(), w->begin(), w->end());
  if (isColourImage(data.anatomyHeader))
    data.anatomyColour = loadColourChannels(anatomy, data.anatomy.grid, read);
  stage(0.5, "anatomy: empty-space cells");
  data.anatomyCells = buildMacrocellGrid(data.anatomy, kAnatomyCellVoxels);
  data.anatomyWindow =
      defaultWindow(data.anatomy, data.anatomyHeader.calMin, data.anatomyHeader.calMax);
  study->framedSphereWorld_ =
      visibleSphereWorld(data.anatomy.grid, data.anatomyCells, data.anatomyWindow);
  if (!withRun) {
    if (!options.opacityMapPath.empty()) throw Error("--opacity-from needs --func FILE");
    return study;
  }
  if (!options.opacityMapPath.empty() && !options.glm) {
    Warnings mapWarnings;
    data.opacityMap = loadStructuralVolume(options.opacityMapPath, mapWarnings, read);
    for (const std::string& w : mapWarnings) data.warnings.push_back("opacity map: " + w);
  }
  FunctionalSeries& f = *data.functional;
  const Grid& anat = data.anatomy.grid;
  if (options.align == Alignment::Fit)
    f.setGrid(Grid::make(f.grid().dims,
                         fitWorldFromVoxel(f.grid().dims, anat.dims, anat.worldFromVoxel),
                         TransformSource::Fit));
  else
    checkPlacement(anat, f.grid(), data.warnings);
  computeActivityOf(options, control, data);
  stage(0.85, "activity: empty-space cells");
  // Preloaded: every time point's cells now, so that playback builds none. (With a cluster
  // size every scene shows its clusters' cells instead.)
  const bool clustered = options.clusters.minVoxels > 1 && !data.model;  // a model: its extent
  if ((f.storage() == TimePointStorage::Preload || !data.differences.empty()) && !clustered)
    data.activityCells = cellsOfEveryTimePoint(
        f, data.baseline,
        study->hasActivityVolumes()
            ? std::function<void(std::int64_t, Volume&)>(
                  [&](std::int64_t t, Volume& out) { study->makeActivity(t, nullptr, out); })
            : nullptr);
  return study;
}

std::int64_t Study::timePoints() const {
  return hasFunctional() ? data_.functional->timePoints() : 0;
}

double Study::repetitionTimeSeconds() const {
  return hasFunctional() ? data_.functional->repetitionTimeSeconds() : 0;
}

void ClusteredActivity::apply(Volume& activity) const {
  if (wholeRun)
    wholeRun->apply(activity);
  else
    removeSmallClusters(activity, positiveThreshold, negativeThreshold, spec);
}

std::shared_ptr<const ClusteredActivity> Study::clusterActivity(double positiveThreshold,
                                                                double negativeThreshold) const {
  if (!hasFunctional() || options_.clusters.minVoxels <= 1 || data_.model) return nullptr;
  auto c = std::make_shared<ClusteredActivity>();
  c->positiveThreshold = positiveThreshold;
  c->negativeThreshold = negativeThreshold;
  c->spec = options_.clusters;
  const FunctionalSeries& f = *data_.functional;
  if (c->spec.wholeRun) {  // one pass for the union over time
    c->wholeRun.emplace(f.grid(), positiveThreshold, negativeThreshold, c->spec);
    Volume v;
    for (std::int64_t t = 0; t < f.timePoints(); ++t) {
      makeActivity(t, nullptr, v);
      c->wholeRun->add(v);
    }
    c->wholeRun->finish();
  }
  // Preloaded, every time point's cells now, so that playback builds none; on demand, as for
  // unclustered activity, the shown time point's when it is shown (setTimePoint): a pass over
  // the whole file here would double the time to the first picture.
  if (f.storage() == TimePointStorage::Preload)
    c->cells = cellsOfEveryTimePoint(
        f, data_.baseline, [&](std::int64_t t, Volume& out) { makeActivity(t, c.get(), out); });
  c->generation = nextGeneration();
  return c;
}

void Study::makeActivity(std::int64_t t, const ClusteredActivity* clustered, Volume& out) const {
  if (data_.model) {
    data_.functional->convertInto(t, out);
    data_.model->cleanInPlace(t, out);
  } else if (!data_.differences.empty()) {
    out = data_.differences[static_cast<std::size_t>(t)];
  } else {
    data_.activitySource->compute(t, out);
  }
  if (clustered) clustered->apply(out);
}

std::shared_ptr<const Volume> Study::activityVolume(std::int64_t t,
                                                    const ClusteredActivity* clustered) const {
  if (!hasActivityVolumes()) return nullptr;
  if (t == std::int64_t(kModelMapTime) && data_.model)  // held by the model: not owned
    return {std::shared_ptr<const Volume>(), &data_.model->map};
  if (t < 0 || t >= timePoints())
    throw Error("time point " + std::to_string(t) + " is outside 0.." +
                std::to_string(timePoints() - 1));
  if (!clustered && !data_.differences.empty())  // held by the study: not owned
    return {std::shared_ptr<const Volume>(), &data_.differences[static_cast<std::size_t>(t)]};
  return recentVolume(t, clustered ? clustered->generation : data_.generation,
                      [&](Volume& out) { makeActivity(t, clustered, out); });
}

std::shared_ptr<const Volume> Study::recentVolume(std::int64_t t, std::uint64_t generation,
                                                  const std::function<void(Volume&)>& make) const {
  std::shared_ptr<Volume> v;
  {
    std::lock_guard lock(activityMutex_);
    for (const HeldActivity& h : recentActivity_)
      if (h.time == t && h.generation == generation) return h.volume;
    // A volume no one holds any more lends its buffer: playback then allocates (and faults
    // in) nothing.
    for (auto it = recentActivity_.begin(); it != recentActivity_.end(); ++it)
      if (it->volume.use_count() == 1) {
        v = std::move(it->volume);
        recentActivity_.erase(it);
        break;
      }
  }
  if (!v) v = std::make_shared<Volume>();
  make(*v);
  std::lock_guard lock(activityMutex_);
  constexpr std::size_t kRecent = 4;  // a view's two neighbours, a slice's, and one spare
  if (recentActivity_.size() >= kRecent) recentActivity_.erase(recentActivity_.begin());
  recentActivity_.push_back({t, generation, v});
  return v;
}

void Study::updateClusters(SceneResources& r) const {
  if (options_.clusters.minVoxels <= 1 || !hasFunctional() || data_.model) return;
  const FunctionalLayer& f = r.scene.functional;
  // One map over |activity| judges both signs at the one threshold.
  const double negative = f.negativeColormap ? f.negativeThreshold : f.threshold;
  if (r.clustered && r.clustered->positiveThreshold == f.threshold &&
      r.clustered->negativeThreshold == negative)
    return;
  r.clustered = clusterActivity(f.threshold, negative);
  r.interpolatedTime = -1;  // both made from the clusters that were
  r.cellsTime = -1;
}

std::unique_ptr<SceneResources> Study::makeScene(const AppearanceOptions& o, double time) {
  auto r = std::make_unique<SceneResources>();
  r->model = data_.model;
  r->anatomyColormap = loadColormap(o.anatomyColormap);
  r->functionalColormap = loadColormap(o.functionalColormap);
  const bool plusMinus = o.negativeColormap != "none";
  if (plusMinus) r->negativeColormap = loadColormap(o.negativeColormap);
  StructuralLayer& a = r->scene.anatomy;
  a.volume = &data_.anatomy;
  a.window = o.window ? Window{o.window->first, o.window->second} : data_.anatomyWindow;
  if (!(a.window.max > a.window.min)) throw Error("--window: MAX must be greater than MIN");
  a.opacityScale = o.anatomyOpacity;
  a.shading = o.shading;
  a.opacity = &r->opacity;
  a.colormap = &r->anatomyColormap;
  a.cells = &data_.anatomyCells;
  if (data_.anatomyColour)
    for (int c = 0; c < 3; ++c) a.colourChannels[c] = &(*data_.anatomyColour)[c];
  FunctionalLayer& f = r->scene.functional;
  f.threshold = o.threshold.value_or(data_.activity.threshold);
  f.negativeThreshold = o.negativeThreshold.value_or(f.threshold);
  f.maxMagnitude = o.maxActivity.value_or(std::max(data_.activity.maxMagnitude, f.threshold * 1.5));
  if (!(f.maxMagnitude > 0)) f.maxMagnitude = 1;
  f.opacityScale = o.functionalOpacity;
  f.colormap = &r->functionalColormap;
  f.negativeColormap = plusMinus ? &r->negativeColormap : nullptr;
  if (o.sign != ActivitySign::Both && !plusMinus)
    throw Error("--sign " + nameOf(activitySignNames(), o.sign) +
                " needs a negative colour map (--neg-cmap is none)");
  showSigns(f, o.sign != ActivitySign::Negative, o.sign != ActivitySign::Positive);
  if (!(o.transparentFloor >= 0 && o.transparentFloor < 1))
    throw Error("--transparent-floor: " + std::to_string(o.transparentFloor) +
                " is outside [0, 1) (a fraction of the threshold)");
  f.thresholdFloor = o.thresholdMode == ThresholdMode::Transparent ? o.transparentFloor : 1;
  // Dual coding: a model's opacity from its z, from 0 to twice the smallest z it shows.
  const Volume* opacityMap = data_.model        ? &data_.model->z
                             : data_.opacityMap ? &*data_.opacityMap
                                                : nullptr;
  if (opacityMap) {
    if (o.projection == Projection::Maximum)
      throw Error(std::string(data_.model ? "--glm" : "--opacity-from") +
                  ": dual coding composites sample by sample; it has no MIP (--func-render mip)");
    f.opacityMap = opacityMap;
    const double full = data_.model && std::isfinite(data_.model->zCutoff)
                            ? 2 * data_.model->zCutoff
                            : kStatisticThreshold;
    const auto [low, high] = o.opacityRange.value_or(std::pair{0.0, full});
    if (!(high > low && low >= 0))
      throw Error("--opacity-range: LOW,HIGH must have 0 <= LOW < HIGH");
    f.opacityLow = low;
    f.opacityHigh = high;
  } else if (o.opacityRange) {
    throw Error("--opacity-range needs --opacity-from FILE or --glm");
  }
  f.projection = o.projection;
  if (!(o.showThroughMm >= 0 && o.showThroughMm <= 1000))
    throw Error("--show-through: a depth in mm (0-1000), or off");
  if (o.showThroughMm > 0 && o.projection == Projection::Maximum)
    throw Error(
        "--show-through veils the anatomy in front of composited activity; it has no "
        "MIP (--func-render mip)");
  r->scene.showThroughMm = o.showThroughMm;
  if (o.overlays.size() > static_cast<std::size_t>(kMaxOverlays))
    throw Error("--overlay: at most " + std::to_string(kMaxOverlays) + " layers (" +
                std::to_string(o.overlays.size()) + " given)");
  for (const OverlayOptions& overlay : o.overlays) {
    auto& held = r->overlays.emplace_back(std::make_unique<OverlayResources>());
    r->scene.overlays.push_back(
        makeOverlayLayer(overlay, overlayData(overlay, r->warnings), *held));
  }
  if (hasFunctional()) {
    updateClusters(*r);
    setTimePoint(*r, time);
  }
  return r;
}

std::string Study::overlayReadout(const OverlayOptions& overlay, Vec3 posWorld) {
  Warnings unused;
  const auto data = overlayData(overlay, unused);
  const Volume& v = data->volume;
  const Vec3 posVoxel = v.grid.voxelFromWorld.transformPoint(posWorld);
  if (overlay.labels) {
    const int label = labelIndexAt(v, posVoxel);
    if (label <= 0) return "";
    const auto name = data->names.find(label);
    return name != data->names.end() ? name->second : "label " + std::to_string(label);
  }
  double value = 0;
  if (!sampleTrilinear(v, posVoxel, value)) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

std::shared_ptr<const OverlayData> Study::overlayData(const OverlayOptions& overlay,
                                                      Warnings& fresh) {
  const std::lock_guard lock(overlayMutex_);
  for (const HeldOverlay& h : overlayFiles_)
    if (h.path == overlay.path && h.memory == overlay.memory && h.labels == overlay.labels)
      return h.data;
  auto data = loadOverlay(overlay, fresh);
  overlayFiles_.push_back({overlay.path, overlay.memory, overlay.labels, data});
  return data;
}

void Study::setTimePoint(SceneResources& r, double time) {
  if (!hasFunctional())
    throw Error("time point " + std::to_string(time) + ": the study has no run");
  FunctionalLayer& f = r.scene.functional;
  FunctionalSeries& series = *data_.functional;
  if (time == kModelMapTime && data_.model) {  // the model's map: one volume, never blended
    f.baseline = &data_.baseline;
    f.current = f.difference = &data_.model->map;
    f.activityCells = &data_.model->mapCells;
    f.residentKey = (data_.generation << 32) | 0xffffffffu;
    f.blend = {};
    f.blendWeight = 0;
    r.shownActivity = {};
    return;
  }
  const double last = static_cast<double>(series.timePoints() - 1);
  if (!(time >= 0 && time <= last))
    throw Error("time point " + std::to_string(time) + " is outside 0.." +
                std::to_string(series.timePoints() - 1));
  const ClusteredActivity* clustered = r.clustered.get();
  const std::vector<MacrocellGrid>& cells = clustered ? clustered->cells : data_.activityCells;
  const auto t0 = static_cast<std::int64_t>(std::floor(time));
  const auto i0 = static_cast<std::size_t>(t0);
  const double fraction = time - static_cast<double>(t0);
  f.baseline = &data_.baseline;
  // An integer time point of this load (or of this clustering) always has the same voxels, held
  // or made again: a GPU may keep it resident under that name.
  const std::uint64_t generation = clustered ? clustered->generation : data_.generation;
  const auto keyOf = [&](std::int64_t t) { return (generation << 32) | std::uint64_t(t + 1); };
  f.residentKey = fraction == 0 ? keyOf(t0) : 0;
  f.blend = {};
  f.blendWeight = fraction;
  const bool volumes = hasActivityVolumes();
  // Both asked for before the last ones are let go, so that a neighbour already made is kept.
  r.shownActivity = {activityVolume(t0, clustered),
                     fraction > 0 ? activityVolume(t0 + 1, clustered) : nullptr};
  const auto& shown = r.shownActivity;
  if (fraction > 0 && volumes)
    for (std::size_t n = 0; n < 2; ++n)  // the neighbours, for a backend that blends them
      f.blend[n] = {shown[n].get(), cells.empty() ? nullptr : &cells[i0 + n],
                    keyOf(t0 + std::int64_t(n))};
  if (fraction > 0) {  // temporal interpolation between t0 and t0 + 1
    if (r.interpolatedTime != time) {
      if (volumes) {
        interpolateVolumes(*shown[0], *shown[1], fraction, r.interpolated);
      } else {
        const Volume before = series.volumeAt(t0);  // a copy: on demand, the cache moves on
        interpolateVolumes(before, series.volumeAt(t0 + 1), fraction, r.interpolated);
      }
      r.interpolatedCells = !cells.empty() ? unionOfRanges(cells[i0], cells[i0 + 1])
                            : volumes      ? buildMacrocellGrid(r.interpolated, kActivityCellVoxels)
                                      : buildDifferenceMacrocellGrid(r.interpolated, data_.baseline,
                                                                     kActivityCellVoxels);
      r.interpolatedTime = time;
    }
    f.current = volumes ? &series.volumeAt(t0) : &r.interpolated;
    f.difference = volumes ? &r.interpolated : nullptr;
    f.activityCells = &r.interpolatedCells;
    return;
  }
  f.current = &series.volumeAt(t0);
  f.difference = shown[0].get();
  if (!cells.empty()) {
    f.activityCells = &cells[i0];
    return;
  }
  if (r.cellsTime != t0) {
    r.currentActivityCells =
        f.difference ? buildMacrocellGrid(*f.difference, kActivityCellVoxels)
                     : buildDifferenceMacrocellGrid(*f.current, *f.baseline, kActivityCellVoxels);
    r.cellsTime = t0;
  }
  f.activityCells = &r.currentActivityCells;
}

ActivityReader Study::activityReader(std::int64_t t, const ClusteredActivity* clustered) const {
  ActivityReader r;
  r.volume_ = activityVolume(t, clustered);
  r.baseline_ = &data_.baseline;
  if (!r.volume_) {  // the time point converted once (on demand a read from the file), kept
    if (t < 0 || t >= timePoints())
      throw Error("time point " + std::to_string(t) + " is outside 0.." +
                  std::to_string(timePoints() - 1));
    constexpr std::uint64_t kConverted = std::uint64_t{1} << 63;  // not an activity's name
    r.current_ = recentVolume(t, data_.generation | kConverted,
                              [&](Volume& out) { data_.functional->convertInto(t, out); });
  }
  return r;
}

double Study::activityAt(std::int64_t t, std::int64_t index,
                         const ClusteredActivity* clustered) const {
  return activityReader(t, clustered)(index);
}

double Study::defaultTime(const SceneResources& r) {
  if (data_.model) return kModelMapTime;
  return double(mostActiveTimePoint(r.scene.functional.threshold, r.clustered.get()));
}

std::int64_t Study::mostActiveTimePoint(double threshold, const ClusteredActivity* clustered) {
  if (!hasFunctional()) return 0;
  const FunctionalSeries& f = *data_.functional;
  const bool volumes = hasActivityVolumes();
  std::vector<double> scores(static_cast<std::size_t>(f.timePoints()));
  parallel::PerThread<Volume> scratch;
  parallel::forEach(std::int64_t{0}, f.timePoints(), [&](std::int64_t t) {
    Volume& v = scratch.local();
    if (volumes)
      makeActivity(t, clustered, v);
    else
      f.convertInto(t, v);
    double score = 0;
    for (std::size_t i = 0; i < v.voxels.size(); ++i) {
      const double m =
          std::abs(volumes ? double(v.voxels[i]) : double(v.voxels[i]) - data_.baseline.voxels[i]);
      if (m >= threshold) score += m;
    }
    scores[static_cast<std::size_t>(t)] = score;
  });
  return std::max_element(scores.begin(), scores.end()) - scores.begin();
}

TimeCourse Study::timeCourse(Vec3 posWorld, const ClusteredActivity* clustered) const {
  TimeCourse c;
  if (!hasFunctional()) return c;
  const auto voxel = nearestVoxel(data_.functional->grid(), posWorld);
  if (!voxel) return c;
  c.functionalIndex = voxel->second;
  const auto i = static_cast<std::size_t>(c.functionalIndex);
  (void)clustered;  // the voxel's own activity, whatever the clusters around it
  c.isActivity = hasActivityVolumes();
  if (const std::shared_ptr<const ModelPicture> model = sharedModel()) {
    std::tie(c.values, c.fitted) = model->course(c.functionalIndex, *data_.functional);
  } else if (!data_.differences.empty()) {
    for (const Volume& a : data_.differences) c.values.push_back(a.voxels[i]);
  } else if (data_.activitySource) {
    c.values = data_.activitySource->course(c.functionalIndex);
  } else {
    c.values = data_.functional->timeCourse(c.functionalIndex);
    c.baseline = data_.baseline.voxels[i];
  }
  return c;
}

std::optional<Vec3> Study::pick(const Scene& view, const RenderParams& params, const Ray& ray,
                                std::int64_t time, const ClusteredActivity* clustered) const {
  Scene scene = view;
  Volume current;
  std::shared_ptr<const Volume> held;
  FunctionalLayer& f = scene.functional;
  f.current = f.baseline = f.difference = nullptr;
  f.activityCells = nullptr;
  const std::shared_ptr<const ModelPicture> model = sharedModel();
  if (params.mode != RenderMode::Structural && model && time == kModelMapTime) {
    f.current = f.difference = &model->map;
    f.baseline = &data_.baseline;
  } else if (params.mode != RenderMode::Structural && hasFunctional()) {
    time = std::clamp<std::int64_t>(time, 0, timePoints() - 1);
    current = data_.functional->convertedVolume(time);  // a copy: the cache is the renderer's
    f.current = &current;
    f.baseline = &data_.baseline;
    held = activityVolume(time, clustered);
    f.difference = held.get();
  }
  const auto depth = cpu::pickDepthMm(scene, params, ray);
  if (!depth) return std::nullopt;
  return ray.originWorld + ray.directionWorld * *depth;
}

std::optional<std::pair<std::array<std::int64_t, 3>, std::int64_t>> nearestVoxel(const Grid& g,
                                                                                 Vec3 posWorld) {
  const Vec3 posVoxel = g.voxelFromWorld.transformPoint(posWorld);
  std::array<std::int64_t, 3> ijk{};
  for (int a = 0; a < 3; ++a) {
    const double r = std::round(posVoxel[a]);
    if (!(r >= 0 && r < static_cast<double>(g.dims[a]))) return std::nullopt;
    ijk[a] = static_cast<std::int64_t>(r);
  }
  return std::pair{ijk, ijk[0] + g.dims[0] * (ijk[1] + g.dims[1] * ijk[2])};
}

std::shared_ptr<const ModelPicture> Study::sharedModel() const {
  std::lock_guard lock(modelMutex_);
  return data_.model;
}

bool Study::showModel(const ModelShown& shown) {
  if (!data_.model) throw Error("the study has no model (--glm)");
  if (shown == modelShownOf(options_)) return false;
  const LoadOptions options = withModelShown(options_, shown);
  auto picture = std::make_shared<const ModelPicture>(redrawModel(*data_.model, options));
  const ActivityScale scale = modelActivityScale(*picture);
  std::lock_guard lock(modelMutex_);
  options_ = options;
  data_.model = std::move(picture);
  data_.activity = scale;
  data_.generation = nextGeneration();  // the cleaned time points change with the shown voxels
  return true;
}

void Study::attachLiveRun(FunctionalSeries run) {
  if (hasFunctional()) throw Error("the study has a run already: a live run needs its own");
  checkPlacement(data_.anatomy.grid, run.grid(), data_.warnings);
  data_.baseline.grid = run.grid();
  data_.baseline.voxels.assign(std::size_t(run.grid().voxelCount()), 0.0f);
  data_.functional.emplace(std::move(run));
  data_.generation = nextGeneration();
}

void Study::appendLiveVolume(const Volume& volume) {
  if (!hasFunctional()) throw Error("the study has no live run");
  data_.functional->append(volume);
}

void Study::setLiveModel(std::shared_ptr<const ModelPicture> model) {
  const ActivityScale scale = modelActivityScale(*model);
  std::lock_guard lock(modelMutex_);
  data_.model = std::move(model);
  data_.activity = scale;
  data_.generation = nextGeneration();
}

std::string layerNameOf(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  for (const char* suffix : {".gz", ".nii"})
    if (name.size() > std::strlen(suffix) && name.ends_with(suffix))
      name.resize(name.size() - std::strlen(suffix));
  return name;
}

std::string activityTitle(const Study& study, double time) {
  if (study.model() && time == kModelMapTime) return "% signal change";
  if (study.isStatisticalMap()) return layerNameOf(study.options().funcPath);
  switch (study.options().activity.measure) {
    case ActivityMeasure::PercentChange:
      return "% signal change";
    case ActivityMeasure::ZScore:
      return "z vs baseline";
    case ActivityMeasure::Difference:
      break;
  }
  return "signal - baseline";
}

}  // namespace boldray::engine
