#pragma once
// Loading an anatomy + functional pair and turning command-line choices into a Scene: shared by
// `render` and the main job (`demo`).

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/appearance/colormap.h"
#include "boldray/render/camera.h"
#include "boldray/render/renderer.h"
#include "boldray/render/scene.h"
#include "boldray/volume/activity.h"
#include "boldray/volume/functional_series.h"

namespace CLI {
class App;
}

namespace boldray::cli {

/// What to load and how.
struct LoadOptions {
  std::string anatPath;
  std::string funcPath;  ///< empty: no functional layer
  TimePointStorage storage = TimePointStorage::Preload;
  std::string align = "header";    ///< "header" (sform/qform) or "fit" (the paper's)
  int baselineVolumes = 1;         ///< baseline = mean of the first N time points
  bool differenceVolumes = false;  ///< precompute current − baseline for every time point
  /// Baseline kind, measure and smoothing beyond the paper (anything but the paper's first-N
  /// difference precomputes one activity volume per time point).
  ActivitySpec activity;
  std::vector<double> blocks;  ///< REST,TASK[,OFFSET] seconds: rest-block baseline
  std::string eventsPath;      ///< BIDS events.tsv: rest-block baseline
  double hrfLagSeconds = 6;    ///< rest starts this long after a task block or event ends
  ClusterSpec clusters;        ///< applied once the thresholds are known (makeScene)
  double maxMemoryGiB = 8;     ///< largest voxel data a file may declare
  /// Called between loading stages with the fraction done and what comes next (the viewer's
  /// progress bar); may be empty.
  std::function<void(double fraction, const char* stage)> onProgress;
};

/// Loaded volumes with the statistics their defaults come from.
struct LoadedData {
  Volume anatomy;
  io::NiftiHeader anatomyHeader;
  std::optional<FunctionalSeries> functional;
  Volume baseline;
  ActivityScale activity;
  Warnings warnings;
  /// Empty-space skipping data made once: the anatomy's value ranges and, when preloaded, the
  /// activity ranges of every time point (so playback and slider moves touch no voxels).
  MacrocellGrid anatomyCells;
  std::optional<std::array<Volume, 3>> anatomyColour;  ///< RGB anatomy: its channels
  std::vector<MacrocellGrid> activityCells;
  MacrocellGrid currentActivityCells;  ///< on demand: rebuilt when the time point changes
  /// One activity volume per time point: with `differenceVolumes`, any measure but the
  /// paper's, a cluster threshold, or a statistical map.
  std::vector<Volume> differences;
  std::int64_t cellsTime = -1;
  bool statisticalMap = false;  ///< a 3D functional file: its values are the activity
  ClusterSpec clusters;         ///< applied (once) by makeScene
  // A fractional time point: the activity (or the run) interpolated, and its cells.
  Volume interpolated;
  MacrocellGrid interpolatedCells;
  double interpolatedTime = -1;

  /// Activity of functional voxel `index` at integer time point `t` (thread-safe reads only).
  double activityAt(std::int64_t t, std::int64_t index) const;
};

/// Loads both files, applies the alignment, computes baseline and activity scale. Warns when
/// the two volumes are in different spaces or do not overlap.
LoadedData loadData(const LoadOptions& options);

/// Appearance choices; empty optionals take the data-driven defaults.
struct AppearanceOptions {
  std::optional<std::pair<double, double>> window;
  std::string anatomyColormap = "gray";
  std::string functionalColormap = "hot";  ///< positive (or, without a negative map, |activity|)
  std::string negativeColormap = "cool";   ///< "none": one map over |activity| (the paper)
  std::optional<double> threshold;
  std::optional<double> negativeThreshold;  ///< default: the threshold
  std::string sign = "both";                ///< both, positive or negative
  std::string projection = "composite";     ///< composite or mip
  std::optional<double> maxActivity;
  bool shading = false;  ///< gradient shading of the anatomy
  double anatomyOpacity = 0.08;
  double functionalOpacity = 0.6;
};

/// Tables and colour maps a Scene points to; owns them so the Scene stays valid.
struct SceneResources {
  OpacityTable opacity;
  Colormap anatomyColormap, functionalColormap, negativeColormap;
  Scene scene;
};

/// Builds the scene for `data` at time point `time` (functional pointers filled when present).
std::unique_ptr<SceneResources> makeScene(LoadedData& data, const AppearanceOptions& options,
                                          std::int64_t time);

/// Points the scene's functional layer at time point `time`; a fractional time interpolates
/// linearly between its two neighbours (temporal interpolation).
void setTimePoint(SceneResources& resources, LoadedData& data, double time);

/// The time point with the most supra-threshold activity (a default worth looking at).
std::int64_t mostActiveTimePoint(LoadedData& data, double threshold);

/// Adds the load and appearance options shared by commands to `cmd`.
void addLoadOptions(CLI::App& cmd, LoadOptions& options, bool anatomyRequired);
void addAppearanceOptions(CLI::App& cmd, AppearanceOptions& options);

/// Parses "WxH" (e.g. 512x512).
std::pair<int, int> parseSize(const std::string& text);

}  // namespace boldray::cli

namespace boldray::cli {

/// Camera and ray-casting choices shared by the rendering commands.
struct ViewOptions {
  std::string size = "512x512";
  double azimuthDeg = 0, elevationDeg = 0, zoom = 1;
  std::optional<std::pair<double, double>> panMm;
  RenderParams params;
  std::optional<std::vector<double>> background;
  std::vector<std::vector<double>> clipPlanes;  ///< NX,NY,NZ,D each (world mm)
  bool cutaway = false;
  bool noOpacityCorrection = false;
  std::string renderer = "fast";  ///< "fast" or "reference"
};

void addViewOptions(CLI::App& cmd, ViewOptions& options);

/// The render parameters and the camera that frames the anatomy, from the options.
struct View {
  int width = 0, height = 0;
  OrbitCamera camera;
  RenderParams params;
};
View makeView(const ViewOptions& options, const Grid& framedGrid, RenderMode mode);

/// The backend named by `--renderer`.
std::unique_ptr<Renderer> makeRenderer(const std::string& name);

}  // namespace boldray::cli
