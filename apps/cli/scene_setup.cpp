#include "scene_setup.h"

#include <tbb/parallel_for.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/util/progress.h"

namespace boldray::cli {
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

/// Empty-space cells of every preloaded time point's activity (on demand: none; they are made
/// when the time point changes).
void buildActivityCells(LoadedData& data) {
  FunctionalSeries& f = *data.functional;
  data.activityCells.clear();
  data.cellsTime = -1;
  data.interpolatedTime = -1;
  if (f.storage() != TimePointStorage::Preload && data.differences.empty()) return;
  // One grid per time point, independent of each other: built on all cores (reading the run's
  // voxels or the precomputed volumes from several threads is safe).
  data.activityCells.resize(static_cast<std::size_t>(f.timePoints()));
  tbb::parallel_for(std::int64_t{0}, f.timePoints(), [&](std::int64_t t) {
    const auto i = static_cast<std::size_t>(t);
    data.activityCells[i] =
        data.differences.empty()
            ? buildDifferenceMacrocellGrid(f.convertedVolume(t), data.baseline, kActivityCellVoxels)
            : buildMacrocellGrid(data.differences[i], kActivityCellVoxels);
  });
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

}  // namespace

double LoadedData::activityAt(std::int64_t t, std::int64_t index) const {
  const auto i = static_cast<std::size_t>(index);
  if (!differences.empty()) return differences[static_cast<std::size_t>(t)].voxels[i];
  return double(functional->valueAt(t, index)) - baseline.voxels[i];
}

LoadedData loadData(const LoadOptions& options) {
  LoadedData data;
  Progress progress("loading", options.funcPath.empty() ? 1 : 2);
  const auto stage = [&](double fraction, const char* what) {
    if (options.onProgress) options.onProgress(fraction, what);
  };
  io::ReadOptions read;
  read.maxDataBytes =
      static_cast<std::int64_t>(options.maxMemoryGiB * double(std::int64_t{1} << 30));
  // The run first, while nothing else is held: its compressed bytes and its voxels are the
  // largest things a load holds at once (dataset 2: 25 + 60 MB). The anatomy's header is
  // checked before, so that a bad anatomy fails at once, not after the run is read.
  io::readNiftiInfo(options.anatPath);
  if (!options.funcPath.empty()) {
    stage(0, "reading the functional run");
    data.functional =
        FunctionalSeries::load(options.funcPath, options.storage, data.warnings, read);
    progress.update(1);
  }
  stage(0.4, "reading the anatomy");
  // Held once, as the bricks the fast renderer samples (int16 where exact).
  data.anatomy = loadStructuralVolume(options.anatPath, data.warnings, read, &data.anatomyHeader,
                                      VolumeStorage::Bricked);
  progress.update(options.funcPath.empty() ? 1 : 2);
  if (isColourImage(data.anatomyHeader))
    data.anatomyColour = loadColourChannels(options.anatPath, data.anatomy.grid, read);
  stage(0.5, "anatomy: empty-space cells");
  data.anatomyCells = buildMacrocellGrid(data.anatomy, kAnatomyCellVoxels);
  if (options.funcPath.empty()) return data;
  progress.finish();
  FunctionalSeries& f = *data.functional;
  const Grid& anat = data.anatomy.grid;
  if (options.align == "fit") {
    f.setGrid(Grid::make(f.grid().dims,
                         fitWorldFromVoxel(f.grid().dims, anat.dims, anat.worldFromVoxel),
                         TransformSource::Fit));
  } else if (options.align != "header") {
    throw Error("--align: '" + options.align + "' is not 'header' or 'fit'");
  } else {
    const Grid& func = f.grid();
    const bool bothPlaced =
        anat.source != TransformSource::Pixdim && func.source != TransformSource::Pixdim;
    if (bothPlaced && anat.transformCode != func.transformCode)
      data.warnings.push_back(
          "WARNING: the anatomy and functional transforms name different "
          "spaces (codes " +
          std::to_string(anat.transformCode) + " and " + std::to_string(func.transformCode) +
          "); the overlay is only right if both are in the same space");
    const auto [alo, ahi] = worldBounds(anat);
    const auto [flo, fhi] = worldBounds(func);
    bool overlap = true;
    for (int a = 0; a < 3; ++a) overlap = overlap && flo[a] < ahi[a] && alo[a] < fhi[a];
    if (!overlap)
      data.warnings.push_back(
          "WARNING: the functional volume does not overlap the anatomy in "
          "world space; nothing of it will show (try --align fit)");
  }
  data.clusters = options.clusters;
  if (f.timePoints() == 1) {
    // A 3D file is a statistical map (z or t, as FSL and SPM write them): its values are the
    // activity, against a baseline of zero.
    data.statisticalMap = true;
    data.baseline = f.volumeAt(0);
    std::fill(data.baseline.voxels.begin(), data.baseline.voxels.end(), 0.0f);
    data.differences = {f.volumeAt(0)};
    data.activity = statisticalMapScale(data.differences[0]);
  } else {
    ActivitySpec spec = options.activity;
    spec.baselineVolumes =
        std::clamp<int>(options.baselineVolumes, 1, static_cast<int>(f.timePoints()));
    if (!options.blocks.empty() || !options.eventsPath.empty()) {
      spec.baseline = BaselineKind::RestBlocks;
      spec.rest = options.eventsPath.empty()
                      ? restFromBlocks(f.timePoints(), f.repetitionTimeSeconds(),
                                       options.blocks.at(0), options.blocks.at(1),
                                       options.blocks.size() > 2 ? options.blocks[2] : 0.0,
                                       options.hrfLagSeconds)
                      : restFromEventsTsv(options.eventsPath, f.timePoints(),
                                          f.repetitionTimeSeconds(), options.hrfLagSeconds);
    }
    stage(0.7, "baseline and activity");
    data.baseline = baselineVolume(f, spec);
    if (!spec.isPaperDifference() || options.differenceVolumes || options.clusters.minVoxels > 1) {
      data.differences = computeActivity(f, spec);
      data.activity = estimateActivityScale(data.differences, data.baseline);
    } else {
      data.activity = estimateActivityScale(f, data.baseline);
    }
  }
  stage(0.85, "activity: empty-space cells");
  buildActivityCells(data);
  return data;
}

std::unique_ptr<SceneResources> makeScene(LoadedData& data, const AppearanceOptions& o,
                                          std::int64_t time) {
  auto r = std::make_unique<SceneResources>();
  r->anatomyColormap = loadColormap(o.anatomyColormap);
  r->functionalColormap = loadColormap(o.functionalColormap);
  const bool plusMinus = o.negativeColormap != "none";
  if (plusMinus) r->negativeColormap = loadColormap(o.negativeColormap);
  StructuralLayer& a = r->scene.anatomy;
  a.volume = &data.anatomy;
  a.window =
      o.window ? Window{o.window->first, o.window->second}
               : defaultWindow(data.anatomy, data.anatomyHeader.calMin, data.anatomyHeader.calMax);
  if (!(a.window.max > a.window.min)) throw Error("--window: MAX must be greater than MIN");
  a.opacityScale = o.anatomyOpacity;
  a.shading = o.shading;
  a.opacity = &r->opacity;
  a.colormap = &r->anatomyColormap;
  a.cells = &data.anatomyCells;
  if (data.anatomyColour)
    for (int c = 0; c < 3; ++c) a.colourChannels[c] = &(*data.anatomyColour)[c];
  FunctionalLayer& f = r->scene.functional;
  f.threshold = o.threshold.value_or(data.activity.threshold);
  f.negativeThreshold = o.negativeThreshold.value_or(f.threshold);
  f.maxMagnitude = o.maxActivity.value_or(std::max(data.activity.maxMagnitude, f.threshold * 1.5));
  if (!(f.maxMagnitude > 0)) f.maxMagnitude = 1;
  f.opacityScale = o.functionalOpacity;
  f.colormap = &r->functionalColormap;
  f.negativeColormap = plusMinus ? &r->negativeColormap : nullptr;
  if (o.sign != "both" && !plusMinus)
    throw Error("--sign " + o.sign + " needs a negative colour map (--neg-cmap is none)");
  if (o.sign == "positive") f.negativeThreshold = INFINITY;
  if (o.sign == "negative") f.threshold = INFINITY;
  if (o.projection != "composite" && o.projection != "mip")
    throw Error("--func-render: '" + o.projection + "' is not composite or mip");
  f.projection = o.projection == "mip" ? Projection::Maximum : Projection::Composite;
  if (data.functional && data.clusters.minVoxels > 1) {
    // Cluster extent depends on the thresholds, so it is applied here, once.
    removeSmallClusters(data.differences, f.threshold,
                        plusMinus ? f.negativeThreshold : f.threshold, data.clusters);
    data.clusters.minVoxels = 0;
    buildActivityCells(data);
  }
  if (data.functional) setTimePoint(*r, data, static_cast<double>(time));
  return r;
}

void setTimePoint(SceneResources& r, LoadedData& data, double time) {
  FunctionalLayer& f = r.scene.functional;
  FunctionalSeries& series = *data.functional;
  const double last = static_cast<double>(series.timePoints() - 1);
  if (!(time >= 0 && time <= last))
    throw Error("time point " + std::to_string(time) + " is outside 0.." +
                std::to_string(series.timePoints() - 1));
  const auto t0 = static_cast<std::int64_t>(std::floor(time));
  const double fraction = time - static_cast<double>(t0);
  f.baseline = &data.baseline;
  if (fraction > 0) {  // temporal interpolation between t0 and t0 + 1
    if (data.interpolatedTime != time) {
      if (!data.differences.empty()) {
        interpolateVolumes(data.differences[static_cast<std::size_t>(t0)],
                           data.differences[static_cast<std::size_t>(t0 + 1)], fraction,
                           data.interpolated);
      } else {
        const Volume before = series.volumeAt(t0);  // a copy: on demand, the cache moves on
        interpolateVolumes(before, series.volumeAt(t0 + 1), fraction, data.interpolated);
      }
      data.interpolatedCells =
          !data.activityCells.empty()
              ? unionOfRanges(data.activityCells[static_cast<std::size_t>(t0)],
                              data.activityCells[static_cast<std::size_t>(t0 + 1)])
              : (!data.differences.empty()
                     ? buildMacrocellGrid(data.interpolated, kActivityCellVoxels)
                     : buildDifferenceMacrocellGrid(data.interpolated, data.baseline,
                                                    kActivityCellVoxels));
      data.interpolatedTime = time;
    }
    if (!data.differences.empty()) {
      f.current = &series.volumeAt(t0);
      f.difference = &data.interpolated;
    } else {
      f.current = &data.interpolated;
      f.difference = nullptr;
    }
    f.activityCells = &data.interpolatedCells;
    return;
  }
  f.current = &series.volumeAt(t0);
  const auto t = static_cast<std::size_t>(t0);
  f.difference = data.differences.empty() ? nullptr : &data.differences[t];
  if (!data.activityCells.empty()) {
    f.activityCells = &data.activityCells[t];
  } else {
    if (data.cellsTime != t0) {
      data.currentActivityCells =
          f.difference ? buildMacrocellGrid(*f.difference, kActivityCellVoxels)
                       : buildDifferenceMacrocellGrid(*f.current, *f.baseline, kActivityCellVoxels);
      data.cellsTime = t0;
    }
    f.activityCells = &data.currentActivityCells;
  }
}

std::int64_t mostActiveTimePoint(LoadedData& data, double threshold) {
  if (!data.functional) return 0;
  FunctionalSeries& f = *data.functional;
  std::int64_t best = 0;
  double bestScore = -1;
  for (std::int64_t t = 0; t < f.timePoints(); ++t) {
    const Volume* activity = data.differences.empty() ? nullptr : &data.differences[t];
    const Volume& v = activity ? *activity : f.volumeAt(t);
    double score = 0;
    for (std::size_t i = 0; i < v.voxels.size(); ++i) {
      const double a =
          std::abs(activity ? double(v.voxels[i]) : double(v.voxels[i]) - data.baseline.voxels[i]);
      if (a >= threshold) score += a;
    }
    if (score > bestScore) bestScore = score, best = t;
  }
  return best;
}

void addLoadOptions(CLI::App& cmd, LoadOptions& o, bool anatomyRequired) {
  auto* anat = cmd.add_option("--anat", o.anatPath,
                              "Structural (anatomical) NIfTI file: .nii, .nii.gz, .hdr/.img");
  if (anatomyRequired) anat->required();
  cmd.add_option("--func", o.funcPath, "Functional NIfTI file: 4D BOLD run (or a 3D map)");
  cmd.add_option("--storage", o.storage,
                 "How time points are held: preload (all converted at load) or ondemand")
      ->transform(CLI::CheckedTransformer(std::map<std::string, TimePointStorage>{
          {"preload", TimePointStorage::Preload}, {"ondemand", TimePointStorage::OnDemand}}));
  cmd.add_option("--align", o.align,
                 "World alignment: header (sform/qform, default) or fit (the paper's: stretch the "
                 "functional box onto the anatomy's)")
      ->check(CLI::IsMember({"header", "fit"}));
  cmd.add_option("--max-memory", o.maxMemoryGiB,
                 "Refuse files that declare more voxel data than this, in GiB")
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--difference-volumes", o.differenceVolumes,
               "Precompute activity volumes (current - baseline) for every time point at load");
  cmd.add_option("--baseline", o.baselineVolumes,
                 "Baseline = mean of the first N time points (default 1: the paper's first volume)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--blocks", o.blocks,
                 "Baseline = mean of the rest blocks of a block design REST,TASK[,OFFSET] in "
                 "seconds (rest first)")
      ->delimiter(',')
      ->expected(2, 3);
  cmd.add_option("--events", o.eventsPath,
                 "Baseline = mean of the volumes outside the events of a BIDS events.tsv "
                 "(onset, duration)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--hrf-lag", o.hrfLagSeconds,
                 "Seconds after a task block or event before volumes count as rest again")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--rolling", o.activity.rollingWindow,
                 "Baseline = mean of the W volumes before each time point")
      ->check(CLI::PositiveNumber)
      ->each([&o](const std::string&) { o.activity.baseline = BaselineKind::Rolling; });
  cmd.add_option("--measure", o.activity.measure,
                 "Activity: difference (value - baseline, the paper), percent (signal change) or "
                 "zscore (against the baseline volumes' standard deviation)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, ActivityMeasure>{{"difference", ActivityMeasure::Difference},
                                                 {"percent", ActivityMeasure::PercentChange},
                                                 {"zscore", ActivityMeasure::ZScore}}));
  cmd.add_option("--smooth-time", o.activity.smoothing,
                 "Temporal smoothing of every voxel: none, moving (average) or gaussian")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, TemporalSmoothing>{{"none", TemporalSmoothing::None},
                                                   {"moving", TemporalSmoothing::MovingAverage},
                                                   {"gaussian", TemporalSmoothing::Gaussian}}));
  cmd.add_option("--smooth-width", o.activity.smoothingWidth,
                 "Width of the temporal smoothing in volumes (moving: window; gaussian: FWHM)")
      ->check(CLI::Range(0.5, 1000.0));
  cmd.add_option("--cluster-size", o.clusters.minVoxels,
                 "Drop supra-threshold clusters smaller than K functional voxels")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--cluster-connectivity", o.clusters.connectivity,
                 "Neighbours of a cluster voxel: 6 (faces), 18 (edges) or 26 (corners)")
      ->check(CLI::IsMember({6, 18, 26}));
  cmd.add_flag("--cluster-run", o.clusters.wholeRun,
               "Judge cluster sizes on the whole run (the union over time), not per time point");
}

void addAppearanceOptions(CLI::App& cmd, AppearanceOptions& o) {
  cmd.add_option("--window", o.window,
                 "Anatomy intensity window MIN,MAX (default: header cal_min/cal_max, else "
                 "2nd-99.8th percentile of non-zero voxels)")
      ->delimiter(',');
  cmd.add_option("--cmap", o.anatomyColormap, "Anatomy colour map (data/colormaps/NAME.json)");
  cmd.add_option("--func-cmap", o.functionalColormap,
                 "Colour map of positive activation over its normalized magnitude");
  cmd.add_option("--neg-cmap", o.negativeColormap,
                 "Colour map of negative activation; none: one map over |activity| (the paper)");
  cmd.add_option("--threshold", o.threshold,
                 "Positive activity below this shows nothing (default: 3.5 x the robust noise "
                 "sigma; 3.1 for a statistical map)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--neg-threshold", o.negativeThreshold,
                 "Negative activity above -T shows nothing (default: --threshold)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--sign", o.sign, "Activation shown: both, positive or negative")
      ->check(CLI::IsMember({"both", "positive", "negative"}));
  cmd.add_option("--func-render", o.projection,
                 "Activation layer: composite (sample by sample) or mip (maximum intensity "
                 "projection, drawn over the anatomy)")
      ->check(CLI::IsMember({"composite", "mip"}));
  cmd.add_option("--max-activity", o.maxActivity,
                 "|activity| shown at full colour (default: 99.95th percentile)")
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--shading", o.shading,
               "Gradient shading of the anatomy (headlight; central differences)");
  cmd.add_option("--opacity", o.anatomyOpacity, "Anatomy peak opacity per voxel step")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--func-opacity", o.functionalOpacity,
                 "Activation opacity per voxel step at full magnitude")
      ->check(CLI::Range(0.0, 1.0));
}

std::pair<int, int> parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1 || w > 16384 || h > 16384)
    throw Error("--size: '" + text + "' is not WIDTHxHEIGHT (1..16384 each, e.g. 512x512)");
  return {w, h};
}

}  // namespace boldray::cli

namespace boldray::cli {

void addViewOptions(CLI::App& cmd, ViewOptions& o) {
  cmd.add_option("--size", o.size, "Image size WIDTHxHEIGHT");
  cmd.add_option("--azimuth", o.azimuthDeg,
                 "Degrees about the superior axis (0: from anterior, 90: from the right)");
  cmd.add_option("--elevation", o.elevationDeg, "Degrees above the axial plane")
      ->check(CLI::Range(-89.9, 89.9));
  cmd.add_option("--zoom", o.zoom, "Zoom factor (>1 closer)")->check(CLI::PositiveNumber);
  cmd.add_option("--pan", o.panMm, "Pan RIGHT,UP in mm")->delimiter(',');
  cmd.add_option("--step", o.params.stepVoxels,
                 "Sampling step in voxels of the anatomy's smallest spacing")
      ->check(CLI::Range(0.05, 16.0));
  cmd.add_option("--terminate-at", o.params.terminateAt,
                 "Early ray termination opacity (1 = the paper's)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_flag(
      "--no-opacity-correction", o.noOpacityCorrection,
      "Do not correct opacity for the step size (reproduces the paper's lighter 2-voxel images)");
  cmd.add_option("--background", o.background, "Background colour R,G,B in 0..1")
      ->delimiter(',')
      ->expected(3);
  cmd.add_option("--clip", o.clipPlanes,
                 "Clip plane NX,NY,NZ,D in world mm: removes the points with N.p > D (up to 3)")
      ->delimiter(',')
      ->expected(4)
      ->take_all()
      ->allow_extra_args(false);
  cmd.add_flag("--cutaway", o.cutaway,
               "Remove only where every clip plane removes (a wedge or corner cut out)");
  cmd.add_option("--renderer", o.renderer,
                 "Backend: fast (SIMD, empty-space skipping) or reference (the scalar oracle)")
      ->check(CLI::IsMember({"fast", "reference"}));
}

std::unique_ptr<Renderer> makeRenderer(const std::string& name) {
  if (name == "reference") return std::make_unique<cpu::ReferenceRenderer>();
  return std::make_unique<cpu::FastRenderer>();
}

View makeView(const ViewOptions& o, const Grid& framedGrid, RenderMode mode) {
  View v;
  std::tie(v.width, v.height) = parseSize(o.size);
  v.params = o.params;
  v.params.mode = mode;
  v.params.opacityCorrection = !o.noOpacityCorrection;
  if (o.background) {
    const auto& b = *o.background;
    v.params.background = {static_cast<float>(b[0]), static_cast<float>(b[1]),
                           static_cast<float>(b[2])};
  }
  if (o.clipPlanes.size() > 3) throw Error("--clip: at most 3 planes");
  for (const std::vector<double>& c : o.clipPlanes) {
    const Vec3 n{c.at(0), c.at(1), c.at(2)};
    if (!(length(n) > 0)) throw Error("--clip: the normal must not be zero");
    v.params.clipPlanes.push_back({normalize(n), c.at(3) / length(n)});
  }
  v.params.cutaway = o.cutaway;
  if (o.cutaway && o.clipPlanes.empty()) throw Error("--cutaway needs --clip planes");
  v.camera = OrbitCamera::fitting(framedGrid, static_cast<double>(v.width) / v.height);
  v.camera.azimuthDeg = o.azimuthDeg;
  v.camera.elevationDeg = o.elevationDeg;
  v.camera.zoom = o.zoom;
  if (o.panMm) std::tie(v.camera.panRightMm, v.camera.panUpMm) = *o.panMm;
  return v;
}

}  // namespace boldray::cli
