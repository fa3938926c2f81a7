#pragma once
// What a front end asks of the engine, as plain typed structs: how to load a study, how the
// picture looks, and how it is viewed. The CLI, the viewer and later front ends fill these;
// the engine validates them once (`Study::load`, `Study::makeScene`, `makeView`), with the
// errors a user sees.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "boldray/engine/model_options.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/render/scene.h"
#include "boldray/volume/activity.h"
#include "boldray/volume/functional_series.h"

namespace boldray::engine {

/// Where the functional run is placed in world space.
enum class Alignment {
  Header,  ///< by each file's sform/qform (default): left is left
  Fit,     ///< the paper's: the functional box stretched onto the anatomy's
};

/// Which sign of the activity is shown.
enum class ActivitySign { Both, Positive, Negative };

/// How the threshold shows activity below it: hidden (hard), or fading out (transparent).
enum class ThresholdMode { Hard, Transparent };

/// The names a front end offers for each enum, in one place (CLI choices, the viewer's copy as
/// CLI arguments, the Python keywords later).
template <typename Enum>
using NamedValues = std::vector<std::pair<std::string, Enum>>;
const NamedValues<RenderMode>& renderModeNames();
const NamedValues<Alignment>& alignmentNames();
const NamedValues<ActivitySign>& activitySignNames();
const NamedValues<ThresholdMode>& thresholdModeNames();
const NamedValues<Projection>& projectionNames();
const NamedValues<TimePointStorage>& storageNames();
const NamedValues<ActivityMeasure>& measureNames();
const NamedValues<TemporalSmoothing>& smoothingNames();
const NamedValues<model::Hrf>& hrfModelNames();
const NamedValues<model::Drift>& driftModelNames();
const NamedValues<model::NoiseModel>& noiseModelChoiceNames();

/// The name of `value` in `names` (e.g. "combined").
template <typename Enum>
std::string nameOf(const NamedValues<Enum>& names, Enum value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

/// Progress of a load: the fraction done and the stage that comes next.
using ProgressCallback = std::function<void(double fraction, const char* stage)>;

/// What to load and how the activity is computed.
struct LoadOptions {
  std::string anatPath;
  std::string funcPath;  ///< empty: no functional layer
  /// In-memory images (Python): used instead of the paths, which then only name them.
  std::shared_ptr<const io::NiftiMemoryImage> anatMemory, funcMemory;
  TimePointStorage storage = TimePointStorage::Preload;
  Alignment align = Alignment::Header;
  int baselineVolumes = 1;         ///< baseline = mean of the first N time points
  bool differenceVolumes = false;  ///< precompute current − baseline for every time point
  /// Baseline kind, measure and smoothing beyond the paper (anything but the paper's first-N
  /// difference precomputes one activity volume per time point).
  ActivitySpec activity;
  std::vector<double> blocks;  ///< REST,TASK[,OFFSET] seconds: rest-block baseline
  std::string eventsPath;      ///< BIDS events.tsv: rest-block baseline (or the model's events)
  /// Fit the run's model (with `eventsPath` or `blocks`) and draw it: its contrast's map,
  /// thresholded, and over time the run cleaned of drift and confounds (see `Study`).
  bool glm = false;
  ModelOptions model;
  /// Dual coding: a map (e.g. a z map) whose magnitude gives the activity its opacity, placed
  /// by its own header; "": opacity from the activity's magnitude.
  std::string opacityMapPath;
  /// Seconds between time points, instead of the header's pixdim[4] (a BIDS sidecar's
  /// RepetitionTime, which BIDS makes authoritative).
  std::optional<double> repetitionTimeSeconds;
  double hrfLagSeconds = 6;  ///< rest starts this long after a task block or event ends
  /// Supra-threshold clusters smaller than this are dropped, judged at the thresholds of each
  /// scene (so they follow the threshold).
  ClusterSpec clusters;
  /// Largest voxel data a file may declare, in GiB; a run to preload that declares more is held
  /// on demand instead (with a warning).
  double maxMemoryGiB = 8;
  /// On demand: MB of converted time points kept for going back and forth (at least one).
  double cacheMb = 64;
  /// Every field (the in-memory images by identity): what a front end compares to know whether
  /// a study must be loaded again.
  bool operator==(const LoadOptions&) const = default;
};

/// Where the anatomy and the run come from: memory when given, else the paths.
io::NiftiSource anatomySource(const LoadOptions& options);
io::NiftiSource functionalSource(const LoadOptions& options);
/// True when a functional run (or map) is to be loaded.
bool hasFunctionalInput(const LoadOptions& options);

/// How a load reports and is stopped; both may be empty.
struct LoadControl {
  ProgressCallback onProgress;
  /// Polled between stages: once true, the load throws `Cancelled`.
  const std::function<bool()>* cancelled = nullptr;
};

/// Thrown by a load that was cancelled.
struct Cancelled : Error {
  using Error::Error;
};

/// One overlay layer as `--overlay FILE[:key=value,…]` gives it (engine/overlays.h parses and
/// loads it): a 3D map by default, shown by the activity's rules; with `labels`, a label image.
struct OverlayOptions {
  std::string path;
  /// An in-memory image (Python) used instead of the path, which then only names it.
  std::shared_ptr<const io::NiftiMemoryImage> memory;
  std::string colormap = "hot";             ///< cmap: positive values (or |value|)
  std::string negativeColormap = "cool";    ///< neg-cmap; none: one map over |value|
  std::optional<double> threshold;          ///< default: 3.1 (a z map's one-sided p < 0.001)
  std::optional<double> negativeThreshold;  ///< neg-threshold; default: the threshold
  /// opacity: a map's per voxel step at full colour; a label's per voxel step.
  double opacity = 0.6;
  ActivitySign sign = ActivitySign::Both;
  ThresholdMode thresholdMode = ThresholdMode::Hard;  ///< transparent: floor 0.5
  LayerBlend blend = LayerBlend::Over;
  bool labels = false;                  ///< a label image
  std::vector<std::string> labelNames;  ///< labels=NAME,NAME: only these (empty: every one)
  bool outline = false;                 ///< only each label's boundary
  bool operator==(const OverlayOptions&) const = default;
};
const NamedValues<LayerBlend>& layerBlendNames();

/// Appearance choices; empty optionals take the data-driven defaults.
struct AppearanceOptions {
  std::optional<std::pair<double, double>> window;
  std::string anatomyColormap = "gray";
  std::string functionalColormap = "hot";  ///< positive (or, without a negative map, |activity|)
  std::string negativeColormap = "cool";   ///< "none": one map over |activity| (the paper)
  std::optional<double> threshold;
  std::optional<double> negativeThreshold;  ///< default: the threshold
  ActivitySign sign = ActivitySign::Both;
  /// Transparent: activity below the threshold stays visible, its opacity falling smoothly to 0
  /// at `transparentFloor` × the threshold ("highlight, don't hide").
  ThresholdMode thresholdMode = ThresholdMode::Hard;
  double transparentFloor = 0.5;
  /// With an opacity map: |map| at zero opacity and at full (default 0 and 3.1, z's p < 0.001).
  std::optional<std::pair<double, double>> opacityRange;
  Projection projection = Projection::Composite;
  std::optional<double> maxActivity;
  bool shading = false;  ///< gradient shading of the anatomy
  double anatomyOpacity = 0.08;
  double functionalOpacity = 0.6;
  /// Activation shown through an opaque anatomy down to this depth below its surface, mm
  /// (render/scene.h: ShowThrough); 0: off.
  double showThroughMm = 0;
  /// Overlay layers over the anatomy and the run, the last on top (at most kMaxOverlays).
  std::vector<OverlayOptions> overlays;
  /// Every field: the render session makes a new scene when any of them changes.
  bool operator==(const AppearanceOptions&) const = default;
};

/// A clip plane as a user gives it: a normal (any length but zero) and an offset in world mm;
/// it removes the points p with normal·p > offset.
struct ClipPlaneSpec {
  Vec3 normal{1, 0, 0};
  double offsetMm = 0;
  bool operator==(const ClipPlaneSpec&) const = default;
};

/// Camera and ray-casting choices of one view.
struct ViewOptions {
  int width = 512, height = 512;
  double azimuthDeg = 0, elevationDeg = 0, zoom = 1;
  double panRightMm = 0, panUpMm = 0;
  double stepVoxels = 1.0;    ///< sample step in voxels of the anatomy's smallest spacing
  double terminateAt = 0.99;  ///< early ray termination opacity
  bool opacityCorrection = true;
  Rgb background{0, 0, 0};
  std::vector<ClipPlaneSpec> clipPlanes;  ///< up to 3
  bool cutaway = false;
  std::string renderer = "auto";  ///< a backend name (`rendererNames()`); auto: the GPU if any
  /// GPU memory the time points kept resident may use, MB (the rest stream, one at a time).
  double gpuMemoryMb = 2048;
  bool operator==(const ViewOptions&) const = default;
};

/// Parses "WxH" (e.g. 512x512) into width and height, 1..16384 each.
std::pair<int, int> parseSize(const std::string& text);

}  // namespace boldray::engine
