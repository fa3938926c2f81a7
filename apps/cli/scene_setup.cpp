#include "scene_setup.h"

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

}  // namespace

LoadedData loadData(const LoadOptions& options) {
  LoadedData data;
  Progress progress("loading", options.funcPath.empty() ? 1 : 2);
  const auto stage = [&](double fraction, const char* what) {
    if (options.onProgress) options.onProgress(fraction, what);
  };
  stage(0, "reading the anatomy");
  io::ReadOptions read;
  read.maxDataBytes =
      static_cast<std::int64_t>(options.maxMemoryGiB * double(std::int64_t{1} << 30));
  data.anatomy = loadStructuralVolume(options.anatPath, data.warnings, read, &data.anatomyHeader);
  progress.update(1);
  if (isColourImage(data.anatomyHeader))
    data.anatomyColour = loadColourChannels(options.anatPath, data.anatomy.grid, read);
  stage(0.2, "anatomy: empty-space cells");
  data.anatomyCells = buildMacrocellGrid(data.anatomy, kAnatomyCellVoxels);
  if (options.funcPath.empty()) return data;
  stage(0.3, "reading the functional run");

  data.functional = FunctionalSeries::load(options.funcPath, options.storage, data.warnings, read);
  progress.update(2);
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
  const int n = std::clamp<int>(options.baselineVolumes, 1, static_cast<int>(f.timePoints()));
  stage(0.7, "baseline and activity scale");
  data.baseline = f.meanVolume(0, n);
  data.activity = estimateActivityScale(f, data.baseline);
  if (options.differenceVolumes) {
    for (std::int64_t t = 0; t < f.timePoints(); ++t) {
      Volume d = f.volumeAt(t);
      for (std::size_t i = 0; i < d.voxels.size(); ++i) d.voxels[i] -= data.baseline.voxels[i];
      data.differences.push_back(std::move(d));
    }
  }
  stage(0.85, "activity: empty-space cells");
  if (f.storage() == TimePointStorage::Preload)
    for (std::int64_t t = 0; t < f.timePoints(); ++t)
      data.activityCells.push_back(
          data.differences.empty()
              ? buildDifferenceMacrocellGrid(f.volumeAt(t), data.baseline, kActivityCellVoxels)
              : buildMacrocellGrid(data.differences[static_cast<std::size_t>(t)],
                                   kActivityCellVoxels));
  return data;
}

std::unique_ptr<SceneResources> makeScene(LoadedData& data, const AppearanceOptions& o,
                                          std::int64_t time) {
  auto r = std::make_unique<SceneResources>();
  r->anatomyColormap = loadColormap(o.anatomyColormap);
  r->functionalColormap = loadColormap(o.functionalColormap);
  StructuralLayer& a = r->scene.anatomy;
  a.volume = &data.anatomy;
  a.window =
      o.window ? Window{o.window->first, o.window->second}
               : defaultWindow(data.anatomy, data.anatomyHeader.calMin, data.anatomyHeader.calMax);
  if (!(a.window.max > a.window.min)) throw Error("--window: MAX must be greater than MIN");
  a.opacityScale = o.anatomyOpacity;
  a.opacity = &r->opacity;
  a.colormap = &r->anatomyColormap;
  a.cells = &data.anatomyCells;
  if (data.anatomyColour)
    for (int c = 0; c < 3; ++c) a.colourChannels[c] = &(*data.anatomyColour)[c];
  FunctionalLayer& f = r->scene.functional;
  f.threshold = o.threshold.value_or(data.activity.threshold);
  f.maxMagnitude = o.maxActivity.value_or(std::max(data.activity.maxMagnitude, f.threshold * 1.5));
  if (!(f.maxMagnitude > 0)) f.maxMagnitude = 1;
  f.opacityScale = o.functionalOpacity;
  f.colormap = &r->functionalColormap;
  if (data.functional) setTimePoint(*r, data, time);
  return r;
}

void setTimePoint(SceneResources& r, LoadedData& data, std::int64_t time) {
  FunctionalLayer& f = r.scene.functional;
  f.current = &data.functional->volumeAt(time);
  f.baseline = &data.baseline;
  const auto t = static_cast<std::size_t>(time);
  f.difference = data.differences.empty() ? nullptr : &data.differences[t];
  if (!data.activityCells.empty()) {
    f.activityCells = &data.activityCells[t];
  } else {
    if (data.cellsTime != time) {
      data.currentActivityCells =
          f.difference ? buildMacrocellGrid(*f.difference, kActivityCellVoxels)
                       : buildDifferenceMacrocellGrid(*f.current, *f.baseline, kActivityCellVoxels);
      data.cellsTime = time;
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
    const Volume& v = f.volumeAt(t);
    double score = 0;
    for (std::size_t i = 0; i < v.voxels.size(); ++i) {
      const double a = std::abs(double(v.voxels[i]) - data.baseline.voxels[i]);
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
}

void addAppearanceOptions(CLI::App& cmd, AppearanceOptions& o) {
  cmd.add_option("--window", o.window,
                 "Anatomy intensity window MIN,MAX (default: header cal_min/cal_max, else "
                 "2nd-99.8th percentile of non-zero voxels)")
      ->delimiter(',');
  cmd.add_option("--cmap", o.anatomyColormap, "Anatomy colour map (data/colormaps/NAME.json)");
  cmd.add_option("--func-cmap", o.functionalColormap,
                 "Activation colour map over normalized |activity|");
  cmd.add_option("--threshold", o.threshold,
                 "|activity| below this shows nothing (default: 3.5 x the robust noise sigma)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-activity", o.maxActivity,
                 "|activity| shown at full colour (default: 99.95th percentile)")
      ->check(CLI::PositiveNumber);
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
  v.camera = OrbitCamera::fitting(framedGrid, static_cast<double>(v.width) / v.height);
  v.camera.azimuthDeg = o.azimuthDeg;
  v.camera.elevationDeg = o.elevationDeg;
  v.camera.zoom = o.zoom;
  if (o.panMm) std::tie(v.camera.panRightMm, v.camera.panUpMm) = *o.panMm;
  return v;
}

}  // namespace boldray::cli
