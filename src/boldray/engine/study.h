#pragma once
// A study: an anatomy, an optional functional run (or statistical map) and the activity computed
// from it — the whole job from files to a Scene, shared by every front end (CLI commands, the
// viewer, and later Python, the web page and batch). See docs/architecture.md.

#include <array>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/appearance/colormap.h"
#include "boldray/engine/glm.h"
#include "boldray/engine/options.h"
#include "boldray/engine/overlays.h"
#include "boldray/io/nifti_header.h"
#include "boldray/render/camera.h"
#include "boldray/render/framing.h"
#include "boldray/render/scene.h"
#include "boldray/volume/activity.h"
#include "boldray/volume/functional_series.h"
#include "boldray/volume/macrocell_grid.h"

namespace boldray::engine {

/// Activity with the clusters smaller than the study's cluster size dropped, judged at one pair
/// of thresholds. Immutable once made, so the views and slices that show it share it freely.
/// A time point's filtered activity is made when asked for (Study::activityVolume).
struct ClusteredActivity {
  double positiveThreshold = 0, negativeThreshold = 0;
  ClusterSpec spec;
  std::optional<RunClusters> wholeRun;  ///< ClusterSpec::wholeRun: the run's clusters
  std::vector<MacrocellGrid>
      cells;  ///< value ranges of every time point, for skipping (preloaded runs; empty on demand)
  std::uint64_t generation = 0;  ///< names these volumes (Scene's residentKey)
  /// Filters one time point's activity in place.
  void apply(Volume& activity) const;
};
/// The loaded volumes with the statistics their defaults come from.
struct StudyData {
  Volume anatomy;
  io::NiftiHeader anatomyHeader;
  Window anatomyWindow;  ///< its default window: cal_min..cal_max, else robust percentiles
  std::optional<FunctionalSeries> functional;
  Volume baseline;
  ActivityScale activity;
  Warnings warnings;
  /// Empty-space skipping data made once: the anatomy's value ranges and, when preloaded, the
  /// activity ranges of every time point (so playback and slider moves touch no voxels).
  MacrocellGrid anatomyCells;
  std::optional<std::array<Volume, 3>> anatomyColour;  ///< RGB anatomy: its channels
  std::vector<MacrocellGrid> activityCells;
  /// Any measure but the paper's, or a cluster size: the activity, made a time point at a time
  /// from the run (so a study holds about the run itself, whatever the measure).
  std::optional<ActivitySource> activitySource;
  /// One activity volume per time point, held: with `differenceVolumes` (the paper's
  /// precomputed condition) or for a statistical map. Never cluster-filtered.
  std::vector<Volume> differences;
  bool statisticalMap = false;       ///< a 3D functional file: its values are the activity
  std::optional<Volume> opacityMap;  ///< dual coding's map (LoadOptions::opacityMapPath)
  /// LoadOptions::glm: the fitted model; its time points' activity is the run cleaned of the
  /// nuisance (% signal change at the voxels it shows), and its map has the time kModelMapTime.
  std::shared_ptr<const ModelPicture> model;
  /// Names this load's volumes for backends that keep time points resident (Scene's
  /// residentKey); unique in the process.
  std::uint64_t generation = 0;
};

/// The "time" of a model's map (LoadOptions::glm): what a study with a model shows when no time
/// point is asked for.
inline constexpr double kModelMapTime = -1;

/// Tables, colour maps and per-view state a Scene points to; owns them so that the Scene stays
/// valid. One per view: two views of one study each have their own.
struct SceneResources {
  OpacityTable opacity;
  Colormap anatomyColormap, functionalColormap, negativeColormap;
  /// With a cluster size: the activity filtered at this scene's thresholds.
  std::shared_ptr<const ClusteredActivity> clustered;
  /// A model's picture, which the scene points into: kept while the scene is (Study::showModel).
  std::shared_ptr<const ModelPicture> model;
  /// The overlay layers' own data (the scene's `overlays` point into them), in their order.
  std::vector<std::unique_ptr<OverlayResources>> overlays;
  /// Warnings of the overlay files this scene loaded first.
  Warnings warnings;
  Scene scene;
  // The time point's derived data: its activity volumes (and a fractional time's next one),
  // on demand its activity cells, a fractional time's activity (or run) interpolated and its
  // cells.
  std::array<std::shared_ptr<const Volume>, 2> shownActivity;
  MacrocellGrid currentActivityCells;
  std::int64_t cellsTime = -1;
  Volume interpolated;
  MacrocellGrid interpolatedCells;
  double interpolatedTime = -1;
};

/// The functional signal at one world point over the run.
struct TimeCourse {
  std::int64_t functionalIndex = -1;  ///< linear index of the nearest functional voxel; −1: none
  /// Activity volumes (any measure but the paper's) as activity around 0, before any cluster
  /// filter (the voxel's own signal); the paper's difference as the raw signal around its
  /// baseline.
  std::vector<float> values;
  double baseline = 0;
  bool isActivity = false;
  /// With a model: `values` is the run cleaned of the nuisance and this the model's fit, both in
  /// % signal change.
  std::vector<float> fitted;
};

/// The activity of one time point, read voxel by voxel (for a slice, or a whole volume): it
/// holds that time point's activity volume, or reads current − baseline from the run.
class ActivityReader {
 public:
  double operator()(std::int64_t index) const {
    const auto i = static_cast<std::size_t>(index);
    if (volume_) return volume_->voxels[i];
    return double(current_->voxels[i]) - baseline_->voxels[i];
  }

 private:
  friend class Study;
  std::shared_ptr<const Volume> volume_;   // activity volumes: the time point's
  std::shared_ptr<const Volume> current_;  // else the time point's signal, converted once
  const Volume* baseline_ = nullptr;
};

class Study {
 public:
  /// Loads both files, applies the alignment, computes baseline, activity and its scale.
  /// Warns when the two volumes are in different spaces or do not overlap. Throws Error with
  /// the file and field for bad input, Cancelled when `control` cancels.
  static std::unique_ptr<Study> load(const LoadOptions& options, const LoadControl& control = {});

  const LoadOptions& options() const { return options_; }
  const StudyData& data() const { return data_; }
  const Warnings& warnings() const { return data_.warnings; }
  const Volume& anatomy() const { return data_.anatomy; }
  bool hasFunctional() const { return data_.functional.has_value(); }
  std::int64_t timePoints() const;
  double repetitionTimeSeconds() const;
  bool isStatisticalMap() const { return data_.statisticalMap; }
  /// The fitted model (LoadOptions::glm), else null. Valid until showModel.
  const ModelPicture* model() const { return data_.model.get(); }
  /// The same, kept alive for a thread other than the one that calls showModel.
  std::shared_ptr<const ModelPicture> sharedModel() const;
  /// Shows another contrast, height threshold or extent of the fitted model without fitting
  /// again (the options then say so). Scenes made before keep the old picture (alive) until they
  /// are made again (makeScene). False when `shown` is what shows already. Throws Error for a
  /// contrast naming an unknown regressor, or without a model.
  bool showModel(const ModelShown& shown);
  /// A live run (engine/live_run.h): `run` becomes the study's run, growing a volume at a time
  /// (appendLiveVolume), and its activity is the live model's picture (setLiveModel, before the
  /// first frame). Throws an Error when the study has a run. Not thread-safe: the caller keeps
  /// other threads from the study while the run grows.
  void attachLiveRun(FunctionalSeries run);
  void appendLiveVolume(const Volume& volume);
  void setLiveModel(std::shared_ptr<const ModelPicture> model);
  /// Default threshold and full-colour magnitude of the activity.
  const ActivityScale& activityScale() const { return data_.activity; }

  /// Builds the scene for `options` at time point `time` (functional pointers filled when
  /// there is a run). Throws Error for bad options (unknown colour map, empty window, …).
  std::unique_ptr<SceneResources> makeScene(const AppearanceOptions& options, double time);
  /// Points the scene's functional layer at time point `time`; a fractional time interpolates
  /// linearly between its two neighbours; kModelMapTime: the model's map. Throws outside
  /// 0..timePoints − 1.
  void setTimePoint(SceneResources& resources, double time);
  /// Makes `resources.clustered` match the scene's thresholds (after a threshold change); a
  /// no-op without a cluster size. Call `setTimePoint` afterwards.
  void updateClusters(SceneResources& resources) const;

  /// The time a picture shows when none is asked for: a model's map (kModelMapTime), else the
  /// time point with the most activity at the scene's threshold and clusters.
  double defaultTime(const SceneResources& resources);
  /// The time point with the most supra-threshold activity (a default worth looking at).
  std::int64_t mostActiveTimePoint(double threshold, const ClusteredActivity* clustered = nullptr);
  /// Whether activity comes as volumes (any measure but the paper's difference, a cluster
  /// size, a statistical map); else it is the run's current − baseline, taken per sample.
  bool hasActivityVolumes() const {
    return data_.activitySource.has_value() || !data_.differences.empty() || data_.model;
  }
  /// The activity volume of integer time point `t`, filtered by `clustered` when given: held,
  /// or made and kept for the next few calls (kModelMapTime: a model's map). Null without
  /// activity volumes. Thread-safe.
  std::shared_ptr<const Volume> activityVolume(std::int64_t t,
                                               const ClusteredActivity* clustered = nullptr) const;
  /// Activity of functional voxel `index` at integer time point `t` (thread-safe; for many
  /// voxels of one time point, an `activityReader`).
  double activityAt(std::int64_t t, std::int64_t index,
                    const ClusteredActivity* clustered = nullptr) const;
  /// The activity of integer time point `t` (filtered by `clustered`), voxel by voxel.
  ActivityReader activityReader(std::int64_t t, const ClusteredActivity* clustered = nullptr) const;
  /// The signal over the run at the functional voxel nearest to `posWorld` (thread-safe).
  TimeCourse timeCourse(Vec3 posWorld, const ClusteredActivity* clustered = nullptr) const;
  /// The activity filtered at these thresholds (null without a cluster size).
  std::shared_ptr<const ClusteredActivity> clusterActivity(double positiveThreshold,
                                                           double negativeThreshold) const;

  /// Picking (a click in 3D): the world point where `ray`'s opacity reaches half its final
  /// value in `view` — its appearance, mode and clip planes — at integer time point `time`;
  /// empty when the ray shows nothing. Thread-safe: reads the time point without the on-demand
  /// cache. `view`'s functional volumes are ignored (taken from the study).
  std::optional<Vec3> pick(const Scene& view, const RenderParams& params, const Ray& ray,
                           std::int64_t time, const ClusteredActivity* clustered = nullptr) const;

  /// An overlay's file, loaded once per path and kind (makeScene uses the same); the warnings of
  /// a file loaded now go to `fresh`. Thread-safe. Throws Error naming the file.
  std::shared_ptr<const OverlayData> overlayData(const OverlayOptions& overlay, Warnings& fresh);
  /// What overlay `overlay` holds at `posWorld`, as a readout says it: a map's value (trilinear,
  /// as the picture samples it) or a label's name, "" outside its grid or where it holds nothing.
  std::string overlayReadout(const OverlayOptions& overlay, Vec3 posWorld);

  /// What the default view frames, in every mode (so switching modes keeps the camera): the
  /// anatomy's voxels inside its default window (render/framing.h).
  const SphereWorld& framedSphereWorld() const { return framedSphereWorld_; }

 private:
  Study() = default;
  static std::unique_ptr<Study> loadTracked(const LoadOptions& options, const LoadControl& control);
  /// Activity of integer time point `t` (filtered by `clustered`) into `out`: a held volume's
  /// copy or one made from the run. Needs activity volumes.
  void makeActivity(std::int64_t t, const ClusteredActivity* clustered, Volume& out) const;
  /// A volume of time point `t` under `generation`, made by `make` unless one of the last few
  /// calls made it. Thread-safe.
  std::shared_ptr<const Volume> recentVolume(std::int64_t t, std::uint64_t generation,
                                             const std::function<void(Volume&)>& make) const;
  LoadOptions options_;
  StudyData data_;
  SphereWorld framedSphereWorld_;
  /// activityVolume's recent volumes; one no longer shown lends its buffer to the next.
  struct HeldActivity {
    std::int64_t time;
    std::uint64_t generation;
    std::shared_ptr<Volume> volume;
  };
  struct HeldOverlay {
    std::string path;
    std::shared_ptr<const io::NiftiMemoryImage> memory;
    bool labels = false;
    std::shared_ptr<const OverlayData> data;
  };
  std::mutex overlayMutex_;
  std::vector<HeldOverlay> overlayFiles_;
  mutable std::mutex modelMutex_;  ///< data_.model, swapped by showModel
  mutable std::mutex activityMutex_;
  mutable std::vector<HeldActivity> recentActivity_;
};

/// What the activity's values are, as a colour bar's title says it: "% signal change" (a
/// model's map, or that measure), "z vs baseline", "signal - baseline", or a statistical map's
/// file name ("zstat1").
std::string activityTitle(const Study& study, double time);

/// A layer's name from its file: the file name without its folder and .nii/.nii.gz.
std::string layerNameOf(const std::string& path);

/// Nearest voxel of `grid` to `posWorld` and its linear index; empty outside the lattice.
std::optional<std::pair<std::array<std::int64_t, 3>, std::int64_t>> nearestVoxel(const Grid& grid,
                                                                                 Vec3 posWorld);

}  // namespace boldray::engine
