#pragma once
// Activity beyond the paper's "current − first volume": which volumes form the baseline (the
// first N, the rest blocks of a design, or a rolling window), how activity is measured (raw
// difference, percent signal change, z-score against the baseline's spread), temporal
// smoothing, cluster-size thresholds, statistical maps, and interpolation between time points.
// Activity is computed one time point at a time from the run (`ActivitySource`): nothing the
// size of the run is made, so a study holds about the run itself whatever the measure.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "boldray/volume/functional_series.h"

namespace boldray {

enum class BaselineKind {
  FirstVolumes,  ///< mean of the first N volumes (N = 1: the paper)
  RestBlocks,    ///< mean of the volumes marked rest (block design or events.tsv)
  Rolling,       ///< mean of the W volumes before each time point
};

enum class ActivityMeasure {
  Difference,     ///< value − baseline (the paper)
  PercentChange,  ///< 100 · (value − baseline) / baseline
  ZScore,         ///< (value − baseline) / σ of the baseline volumes
};

enum class TemporalSmoothing { None, MovingAverage, Gaussian };

struct ActivitySpec {
  BaselineKind baseline = BaselineKind::FirstVolumes;
  int baselineVolumes = 1;  ///< FirstVolumes: N
  std::vector<bool> rest;   ///< RestBlocks: one flag per time point
  int rollingWindow = 10;   ///< Rolling: W volumes
  ActivityMeasure measure = ActivityMeasure::Difference;
  TemporalSmoothing smoothing = TemporalSmoothing::None;
  double smoothingWidth = 3;  ///< moving average: window in volumes; Gaussian: FWHM in volumes
  /// True for what the paper does (first-volume difference, no smoothing): the renderer can then
  /// subtract per sample and nothing needs precomputing.
  bool isPaperDifference() const;
  bool operator==(const ActivitySpec&) const = default;
};

/// Rest flags of a block design: blocks of `restSeconds` rest and `taskSeconds` task
/// alternating from `offsetSeconds` (rest first). A volume counts as rest only when it and the
/// moment `lagSeconds` before it are both in rest, so the haemodynamic tail of a task block is
/// not taken for baseline.
std::vector<bool> restFromBlocks(std::int64_t timePoints, double trSeconds, double restSeconds,
                                 double taskSeconds, double offsetSeconds, double lagSeconds = 6);
/// Rest flags from a BIDS events.tsv (columns onset and duration, seconds): a volume is rest
/// when no event (extended by `lagSeconds`) covers it. Throws an Error naming the file and line.
std::vector<bool> restFromEventsTsv(const std::string& path, std::int64_t timePoints,
                                    double trSeconds, double lagSeconds = 6);

/// Weights of the temporal smoothing kernel over offsets −r..r (one weight, 1, for None).
std::vector<double> smoothingWeights(TemporalSmoothing kind, double width);

/// Smooths every voxel's time course in place (edges renormalized, so a constant stays put).
void smoothOverTime(std::vector<Volume>& series, TemporalSmoothing kind, double width);

/// The activity of a run, one time point at a time: the fixed baseline's mean and σ and the
/// brain mask are made at construction (one pass over the baseline volumes); `compute(t)` reads
/// the time points it needs (t, its smoothing neighbours, a rolling window) from the series.
/// Voxels whose baseline is below a fifth of the brain's 98th percentile get 0 for percent
/// change and z-score (outside the brain both are noise over nothing).
class ActivitySource {
 public:
  /// Throws an Error for a spec the run cannot satisfy (no rest volume, a z-score over one).
  ActivitySource(const FunctionalSeries& series, const ActivitySpec& spec);
  std::int64_t timePoints() const { return series_->timePoints(); }
  /// Activity at time point `t` into `out`, reusing its buffer. Safe from any thread.
  void compute(std::int64_t t, Volume& out) const;
  /// Activity of voxel `index` at every time point.
  std::vector<float> course(std::int64_t index) const;
  /// The fixed baseline's mean per voxel, when it is the run's own (no smoothing, not
  /// Rolling): what baselineVolume gives, made in the same pass as σ. Else nothing.
  std::optional<Volume> rawBaselineMean() const;

 private:
  /// The (smoothed) signal of time point `t`, per voxel.
  void signalInto(std::int64_t t, Volume& out) const;
  double signalAt(std::int64_t t, std::int64_t index) const;
  /// Mean and σ per voxel over the baseline volumes of time point `t`.
  void baselineStatistics(std::int64_t t, std::vector<double>& mean,
                          std::vector<double>& sigma) const;
  /// The same for the fixed baseline, in one parallel pass over its volumes.
  void fixedBaselineStatistics();
  double measure(double value, double mean, double sigma, std::size_t i) const;

  const FunctionalSeries* series_;
  ActivitySpec spec_;
  std::vector<double> weights_;       // smoothing over offsets −r..r
  std::vector<double> mean_, sigma_;  // the fixed baseline's (not Rolling)
  std::vector<std::uint8_t> brain_;
};

/// One activity volume per time point of `series` (for `--difference-volumes`: the paper's
/// precomputed condition).
std::vector<Volume> computeActivity(const FunctionalSeries& series, const ActivitySpec& spec);

/// The baseline volume the spec uses for display (for Rolling: the mean of the first W).
Volume baselineVolume(FunctionalSeries& series, const ActivitySpec& spec);

/// Cluster-size threshold: in each volume, supra-threshold voxels (activity ≥ positive or
/// ≤ −negative, each sign on its own) in connected clusters of fewer than `minVoxels` voxels
/// are set to 0. `connectivity` is 6 (faces), 18 (and edges) or 26 (and corners). With
/// `wholeRun`, clusters are those of the union over time of each sign's supra-threshold voxels,
/// and a voxel outside a large enough one is cleared at every time point.
struct ClusterSpec {
  int minVoxels = 0;
  int connectivity = 26;
  bool wholeRun = false;
  bool operator==(const ClusterSpec&) const = default;
};
void removeSmallClusters(std::vector<Volume>& activity, double positiveThreshold,
                         double negativeThreshold, const ClusterSpec& spec);
/// The same for one time point's activity, judged on its own (ClusterSpec::wholeRun ignored).
void removeSmallClusters(Volume& activity, double positiveThreshold, double negativeThreshold,
                         const ClusterSpec& spec);

/// ClusterSpec::wholeRun: the clusters of the union over time of each sign's supra-threshold
/// voxels, gathered a time point at a time.
class RunClusters {
 public:
  RunClusters(const Grid& grid, double positiveThreshold, double negativeThreshold,
              const ClusterSpec& spec);
  /// Adds one time point's supra-threshold voxels to the unions (before `finish`).
  void add(const Volume& activity);
  /// Labels the unions' clusters.
  void finish();
  /// Clears the supra-threshold voxels of `activity` outside a large enough cluster.
  void apply(Volume& activity) const;

 private:
  std::array<std::int64_t, 3> dims_;
  double positive_, negative_;
  ClusterSpec spec_;
  std::array<std::vector<std::uint8_t>, 2> union_;  // then: kept voxels, per sign
};

/// Sizes of the clusters of `mask` (x fastest in `dims`), one label per voxel (0 = none).
std::vector<std::int64_t> labelClusters(const std::vector<std::uint8_t>& mask,
                                        const std::array<std::int64_t, 3>& dims, int connectivity,
                                        std::vector<std::int32_t>& labels);

/// Activity at fractional time `t` ∈ [0, n − 1]: linear between the two nearest time points.
void interpolateVolumes(const Volume& before, const Volume& after, double fraction, Volume& out);

}  // namespace boldray
