#include "boldray/volume/activity.h"
#include "boldray/util/parallel.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "boldray/util/bulk_memory.h"
#include "boldray/volume/cluster_fill.h"
#include "boldray/volume/statistics.h"

namespace boldray {
namespace {

bool inRestBlock(double seconds, double rest, double task, double offset) {
  if (seconds < offset) return true;  // before the first block: nothing has happened yet
  const double phase = std::fmod(seconds - offset, rest + task);
  return phase < rest;
}

/// Indices of the volumes the baseline of time point `t` averages.
std::vector<std::int64_t> baselineVolumesOf(const ActivitySpec& spec, std::int64_t n,
                                            std::int64_t t) {
  std::vector<std::int64_t> picks;
  switch (spec.baseline) {
    case BaselineKind::FirstVolumes:
      for (std::int64_t i = 0; i < std::clamp<std::int64_t>(spec.baselineVolumes, 1, n); ++i)
        picks.push_back(i);
      break;
    case BaselineKind::RestBlocks:
      for (std::int64_t i = 0; i < n; ++i)
        if (spec.rest[static_cast<std::size_t>(i)]) picks.push_back(i);
      break;
    case BaselineKind::Rolling: {
      const std::int64_t w = std::max(1, spec.rollingWindow);
      for (std::int64_t i = std::max<std::int64_t>(0, t - w); i < t; ++i) picks.push_back(i);
      if (picks.empty()) picks.push_back(0);  // the first volume is its own baseline
      break;
    }
  }
  return picks;
}

}  // namespace

bool ActivitySpec::isPaperDifference() const {
  return baseline == BaselineKind::FirstVolumes && measure == ActivityMeasure::Difference &&
         smoothing == TemporalSmoothing::None;
}

std::vector<bool> restFromBlocks(std::int64_t n, double tr, double rest, double task, double offset,
                                 double lag) {
  if (!(rest > 0) || !(task > 0) || !(tr > 0))
    throw Error("--blocks: the rest and task durations and the TR must be positive");
  std::vector<bool> flags(static_cast<std::size_t>(n));
  for (std::int64_t t = 0; t < n; ++t) {
    const double s = static_cast<double>(t) * tr;
    flags[static_cast<std::size_t>(t)] = inRestBlock(s, rest, task, offset) &&
                                         inRestBlock(std::max(0.0, s - lag), rest, task, offset);
  }
  return flags;
}

std::vector<bool> restFromEventsTsv(const std::string& path, std::int64_t n, double tr,
                                    double lag) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the events file");
  if (!(tr > 0)) throw Error(path + ": the run has no TR, so event times cannot be placed");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty (expected a header line)");
  std::vector<std::string> columns;
  {
    std::istringstream header(line);
    for (std::string c; std::getline(header, c, '\t');) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      columns.push_back(c);
    }
  }
  const auto column = [&](const char* name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end())
      throw Error(path + ": no '" + name + "' column (BIDS events.tsv needs onset and duration)");
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::size_t onsetColumn = column("onset"), durationColumn = column("duration");
  std::vector<bool> flags(static_cast<std::size_t>(n), true);
  for (int lineNo = 2; std::getline(in, line); ++lineNo) {
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string c; std::getline(row, c, '\t');) cells.push_back(c);
    double onset = 0, duration = 0;
    try {
      onset = std::stod(cells.at(onsetColumn));
      duration = std::stod(cells.at(durationColumn));
    } catch (const std::exception&) {
      throw Error(path + ":" + std::to_string(lineNo) + ": onset and duration must be numbers");
    }
    if (!(duration >= 0))
      throw Error(path + ":" + std::to_string(lineNo) + ": duration must not be negative");
    for (std::int64_t t = 0; t < n; ++t) {
      const double s = static_cast<double>(t) * tr;
      if (s >= onset && s < onset + duration + lag) flags[static_cast<std::size_t>(t)] = false;
    }
  }
  return flags;
}

std::vector<double> smoothingWeights(TemporalSmoothing kind, double width) {
  if (kind == TemporalSmoothing::MovingAverage) {
    const int r = std::max(0, static_cast<int>(std::lround(width)) / 2);
    return std::vector<double>(static_cast<std::size_t>(2 * r + 1), 1.0);
  }
  if (kind == TemporalSmoothing::None) return {1.0};
  const double sigma = std::max(width, 1e-3) / 2.3548;  // FWHM → σ
  const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> weights;
  for (int o = -r; o <= r; ++o) weights.push_back(std::exp(-0.5 * o * o / (sigma * sigma)));
  return weights;
}

void smoothOverTime(std::vector<Volume>& series, TemporalSmoothing kind, double width) {
  if (kind == TemporalSmoothing::None || series.size() < 2) return;
  const std::vector<double> weights = smoothingWeights(kind, width);
  const int r = static_cast<int>(weights.size() / 2);
  const auto n = static_cast<std::int64_t>(series.size());
  const std::size_t voxels = series.front().voxels.size();
  std::vector<float> course(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < voxels; ++i) {
    for (std::int64_t t = 0; t < n; ++t)
      course[static_cast<std::size_t>(t)] = series[static_cast<std::size_t>(t)].voxels[i];
    for (std::int64_t t = 0; t < n; ++t) {
      double sum = 0, weight = 0;
      for (int o = -r; o <= r; ++o) {
        const std::int64_t s = t + o;
        if (s < 0 || s >= n) continue;
        const double w = weights[static_cast<std::size_t>(o + r)];
        sum += w * course[static_cast<std::size_t>(s)];
        weight += w;
      }
      series[static_cast<std::size_t>(t)].voxels[i] = static_cast<float>(sum / weight);
    }
  }
}

ActivitySource::ActivitySource(const FunctionalSeries& series, const ActivitySpec& spec)
    : series_(&series),
      spec_(spec),
      weights_(smoothingWeights(spec.smoothing, spec.smoothingWidth)) {
  const std::int64_t n = series.timePoints();
  if (spec.baseline == BaselineKind::RestBlocks) {
    if (spec.rest.size() != static_cast<std::size_t>(n))
      throw Error("rest blocks: " + std::to_string(spec.rest.size()) + " flags for " +
                  std::to_string(n) + " time points");
    if (std::none_of(spec.rest.begin(), spec.rest.end(), [](bool r) { return r; }))
      throw Error("rest blocks: no time point of the run is rest");
  }
  const bool fixedBaseline = spec.baseline != BaselineKind::Rolling;
  if (spec.measure == ActivityMeasure::ZScore && fixedBaseline &&
      baselineVolumesOf(spec, n, 0).size() < 2)
    throw Error("z-score needs a baseline of at least 2 volumes (its spread)");
  if (fixedBaseline) fixedBaselineStatistics();
  brain_.assign(static_cast<std::size_t>(series.grid().voxelCount()), 1);
  if (spec.measure == ActivityMeasure::Difference) return;
  std::vector<double> m0 = mean_, s0;
  if (!fixedBaseline) baselineStatistics(std::min<std::int64_t>(n - 1, 10), m0, s0);
  std::vector<float> asFloat(m0.begin(), m0.end());
  const double top[1] = {0.98};
  const double level = 0.2 * percentilesOfNonZero(asFloat, top)[0];
  for (std::size_t i = 0; i < brain_.size(); ++i) brain_[i] = m0[i] > level && m0[i] > 0;
}

void ActivitySource::signalInto(std::int64_t t, Volume& out) const {
  if (weights_.size() == 1) return series_->convertInto(t, out);
  // The same sums, in the same order, as smoothOverTime's over each voxel's time course.
  std::vector<FunctionalSeries::WeightedTime> terms;
  const int r = static_cast<int>(weights_.size() / 2);
  for (int o = -r; o <= r; ++o) {
    const std::int64_t s = t + o;
    if (s >= 0 && s < series_->timePoints())
      terms.push_back({s, weights_[static_cast<std::size_t>(o + r)]});
  }
  series_->weightedSumInto(terms, out);
}

double ActivitySource::signalAt(std::int64_t t, std::int64_t index) const {
  if (weights_.size() == 1) return series_->valueAt(t, index);
  double sum = 0, weight = 0;
  const int r = static_cast<int>(weights_.size() / 2);
  for (int o = -r; o <= r; ++o) {
    const std::int64_t s = t + o;
    if (s < 0 || s >= series_->timePoints()) continue;
    const double w = weights_[static_cast<std::size_t>(o + r)];
    sum += w * series_->valueAt(s, index);
    weight += w;
  }
  return static_cast<float>(sum / weight);
}

void ActivitySource::baselineStatistics(std::int64_t t, std::vector<double>& mean,
                                        std::vector<double>& sigma) const {
  const std::vector<std::int64_t> picks = baselineVolumesOf(spec_, series_->timePoints(), t);
  const std::size_t voxels = static_cast<std::size_t>(series_->grid().voxelCount());
  mean.assign(voxels, 0);
  sigma.assign(voxels, 0);
  // Two passes (mean, then squared deviations), each reading the picked time points.
  thread_local Volume signal;
  for (std::int64_t p : picks) {
    signalInto(p, signal);
    for (std::size_t i = 0; i < voxels; ++i) mean[i] += signal.voxels[i];
  }
  const double count = static_cast<double>(picks.size());
  for (double& m : mean) m /= count;
  if (picks.size() < 2) return;
  for (std::int64_t p : picks) {
    signalInto(p, signal);
    for (std::size_t i = 0; i < voxels; ++i) {
      const double d = signal.voxels[i] - mean[i];
      sigma[i] += d * d;
    }
  }
  for (double& v : sigma) v = std::sqrt(v / (count - 1));
}

void ActivitySource::fixedBaselineStatistics() {
  // One pass, not baselineStatistics' two: each part reads a run of consecutive baseline
  // volumes (so an on-demand run is inflated once, in order, per part), keeping Welford's running
  // mean and sum of squared deviations; the parts are then combined (Chan, Golub and LeVeque).
  // Within rounding of the two-pass values, and every core inflates.
  const std::vector<std::int64_t> picks = baselineVolumesOf(spec_, series_->timePoints(), 0);
  const auto voxels = static_cast<std::size_t>(series_->grid().voxelCount());
  const std::size_t parts = std::clamp<std::size_t>(
      static_cast<std::size_t>(parallel::concurrency()), 1, std::min<std::size_t>(8, picks.size()));
  struct Part {
    double count = 0;
    std::vector<double> mean, squares;
  };
  std::vector<Part> part(parts);
  parallel::forEach(std::size_t{0}, parts, [&](std::size_t k) {
    Part& p = part[k];
    p.mean.assign(voxels, 0);
    p.squares.assign(voxels, 0);
    Volume signal;
    for (std::size_t j = picks.size() * k / parts; j < picks.size() * (k + 1) / parts; ++j) {
      signalInto(picks[j], signal);
      p.count += 1;
      const double inverse = 1 / p.count;
      for (std::size_t i = 0; i < voxels; ++i) {
        const double x = signal.voxels[i], d = x - p.mean[i];
        p.mean[i] += d * inverse;
        p.squares[i] += d * (x - p.mean[i]);
      }
    }
  });
  for (std::size_t k = 1; k < parts; ++k) {
    Part &a = part[0], &b = part[k];
    const double n = a.count + b.count;
    for (std::size_t i = 0; i < voxels; ++i) {
      const double d = b.mean[i] - a.mean[i];
      a.mean[i] += d * b.count / n;
      a.squares[i] += b.squares[i] + d * d * a.count * b.count / n;
    }
    a.count = n;
  }
  mean_ = std::move(part[0].mean);
  sigma_ = std::move(part[0].squares);
  const double count = part[0].count;
  for (double& v : sigma_) v = count > 1 ? std::sqrt(v / (count - 1)) : 0.0;
}

std::optional<Volume> ActivitySource::rawBaselineMean() const {
  if (spec_.baseline == BaselineKind::Rolling || weights_.size() != 1) return std::nullopt;
  Volume mean;
  mean.grid = series_->grid();
  mean.voxels.assign(mean_.begin(), mean_.end());
  return mean;
}

namespace {

/// The measure's rule, stated once: for one voxel (`course`) and, hoisted out of the loop, for
/// every voxel of a time point (`compute`).
template <ActivityMeasure M>
double measured(double value, double mean, double sigma, bool brain) {
  const double d = value - mean;
  double out = d;
  if constexpr (M == ActivityMeasure::PercentChange)
    out = brain ? 100.0 * d / mean : 0.0;
  else if constexpr (M == ActivityMeasure::ZScore)
    out = brain && sigma > 1e-6 * std::abs(mean) && sigma > 0 ? d / sigma : 0.0;
  return std::isfinite(out) ? out : 0.0;
}

/// Calls `f` with the measure as a compile-time constant.
template <class F>
void withMeasure(ActivityMeasure m, F&& f) {
  using enum ActivityMeasure;
  switch (m) {
    case Difference:
      return f(std::integral_constant<ActivityMeasure, Difference>{});
    case PercentChange:
      return f(std::integral_constant<ActivityMeasure, PercentChange>{});
    case ZScore:
      return f(std::integral_constant<ActivityMeasure, ZScore>{});
  }
}

}  // namespace

double ActivitySource::measure(double value, double mean, double sigma, std::size_t i) const {
  double out = 0;
  withMeasure(spec_.measure, [&](auto m) {
    out = measured<decltype(m)::value>(value, mean, sigma, brain_[i] != 0);
  });
  return out;
}

void ActivitySource::compute(std::int64_t t, Volume& out) const {
  thread_local std::vector<double> rollingMean, rollingSigma;
  signalInto(t, out);  // then measured in place
  const bool fixedBaseline = spec_.baseline != BaselineKind::Rolling;
  if (!fixedBaseline) baselineStatistics(t, rollingMean, rollingSigma);
  const std::vector<double>& mean = fixedBaseline ? mean_ : rollingMean;
  const std::vector<double>& sigma = fixedBaseline ? sigma_ : rollingSigma;
  withMeasure(spec_.measure, [&](auto m) {
    for (std::size_t i = 0; i < out.voxels.size(); ++i)
      out.voxels[i] = static_cast<float>(
          measured<decltype(m)::value>(out.voxels[i], mean[i], sigma[i], brain_[i] != 0));
  });
}

std::vector<float> ActivitySource::course(std::int64_t index) const {
  const std::int64_t n = series_->timePoints();
  const auto i = static_cast<std::size_t>(index);
  std::vector<float> values(static_cast<std::size_t>(n));
  for (std::int64_t t = 0; t < n; ++t) {
    double mean = 0, sigma = 0;
    if (spec_.baseline != BaselineKind::Rolling) {
      mean = mean_[i];
      sigma = sigma_[i];
    } else {  // baselineStatistics at one voxel
      const std::vector<std::int64_t> picks = baselineVolumesOf(spec_, n, t);
      for (std::int64_t p : picks) mean += static_cast<float>(signalAt(p, index));
      mean /= static_cast<double>(picks.size());
      if (picks.size() > 1) {
        for (std::int64_t p : picks) {
          const double d = static_cast<float>(signalAt(p, index)) - mean;
          sigma += d * d;
        }
        sigma = std::sqrt(sigma / (static_cast<double>(picks.size()) - 1));
      }
    }
    values[static_cast<std::size_t>(t)] =
        static_cast<float>(measure(static_cast<float>(signalAt(t, index)), mean, sigma, i));
  }
  return values;
}

std::vector<Volume> computeActivity(const FunctionalSeries& series, const ActivitySpec& spec) {
  const ActivitySource source(series, spec);
  std::vector<Volume> activity(static_cast<std::size_t>(series.timePoints()));
  parallel::forEach(std::int64_t{0}, series.timePoints(), [&](std::int64_t t) {
    source.compute(t, activity[static_cast<std::size_t>(t)]);
  });
  return activity;
}

Volume baselineVolume(FunctionalSeries& series, const ActivitySpec& spec) {
  const std::int64_t n = series.timePoints();
  const std::vector<std::int64_t> picks = baselineVolumesOf(
      spec, n,
      spec.baseline == BaselineKind::Rolling ? std::min<std::int64_t>(n, spec.rollingWindow) : 0);
  Volume mean;
  mean.grid = series.grid();
  std::vector<double> sum(static_cast<std::size_t>(series.grid().voxelCount()), 0.0);
  Volume v;  // not the series' cache: that keeps what is shown
  for (std::int64_t p : picks) {
    series.convertInto(p, v);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += v.voxels[i];
  }
  mean.voxels.resize(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i)
    mean.voxels[i] = static_cast<float>(sum[i] / static_cast<double>(picks.size()));
  return mean;
}

std::vector<std::array<int, 3>> neighbourOffsets(int connectivity) {
  if (connectivity != 6 && connectivity != 18 && connectivity != 26)
    throw Error("cluster connectivity must be 6, 18 or 26, not " + std::to_string(connectivity));
  std::vector<std::array<int, 3>> offsets;
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) {
        const int order = std::abs(x) + std::abs(y) + std::abs(z);
        if (order == 0 || (connectivity == 6 && order > 1) || (connectivity == 18 && order > 2))
          continue;
        offsets.push_back({x, y, z});
      }
  return offsets;
}

std::vector<std::int64_t> labelClusters(const std::vector<std::uint8_t>& mask,
                                        const std::array<std::int64_t, 3>& d, int connectivity,
                                        std::vector<std::int32_t>& labels) {
  const std::vector<std::array<int, 3>> offsets = neighbourOffsets(connectivity);
  labels.assign(mask.size(), 0);
  std::vector<std::int64_t> sizes{0};  // label 0 = background
  std::vector<std::int64_t> members;
  for (std::size_t seed = 0; seed < mask.size(); ++seed) {
    if (!mask[seed] || labels[seed]) continue;
    members.clear();
    sizes.push_back(fillCluster(
        static_cast<std::int64_t>(seed), static_cast<std::int32_t>(sizes.size()), d, offsets,
        labels, members, [&](std::int64_t j) { return mask[std::size_t(j)] != 0; }));
  }
  return sizes;
}

namespace {

/// Whether `a` is supra-threshold for sign index `s` (0: positive, 1: negative).
bool isSupra(float a, int s, double positive, double negative) {
  return s == 0 ? a >= positive && a > 0 : a <= -negative && a < 0;
}

/// Clears the supra-threshold voxels of sign `s` that `keep` does not hold.
void clearUnkept(Volume& v, int s, double positive, double negative,
                 const std::vector<std::uint8_t>& keep) {
  for (std::size_t i = 0; i < v.voxels.size(); ++i)
    if (!keep[i] && isSupra(v.voxels[i], s, positive, negative)) v.voxels[i] = 0;
}

/// The voxels of `mask` in clusters of at least `minVoxels`, into `keep`.
void keptVoxels(const std::vector<std::uint8_t>& mask, const std::array<std::int64_t, 3>& dims,
                const ClusterSpec& spec, std::vector<std::uint8_t>& keep) {
  thread_local std::vector<std::int32_t> labels;  // reused: fresh ones cost more in page faults
  const std::vector<std::int64_t> sizes = labelClusters(mask, dims, spec.connectivity, labels);
  keep.resize(mask.size());
  for (std::size_t i = 0; i < mask.size(); ++i)
    keep[i] = labels[i] && sizes[static_cast<std::size_t>(labels[i])] >= spec.minVoxels;
}

}  // namespace

void removeSmallClusters(Volume& activity, double positive, double negative,
                         const ClusterSpec& spec) {
  if (spec.minVoxels <= 1) return;
  // Supra-threshold voxels are few (activation and a tail of noise): only they are labelled
  // and visited, so a time point costs one pass over its voxels, not a pass per step per sign.
  const std::vector<std::array<int, 3>> offsets = neighbourOffsets(spec.connectivity);
  std::vector<float>& a = activity.voxels;
  thread_local std::vector<std::int32_t> labels;  // all 0 between calls
  thread_local std::vector<std::int64_t> supra, members;
  if (labels.size() != a.size()) labels.assign(a.size(), 0);
  supra.clear();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (isSupra(a[i], 0, positive, negative) || isSupra(a[i], 1, positive, negative))
      supra.push_back(static_cast<std::int64_t>(i));
  std::int32_t label = 0;
  for (const std::int64_t seed : supra) {
    if (labels[static_cast<std::size_t>(seed)]) continue;
    const int s = a[static_cast<std::size_t>(seed)] > 0 ? 0 : 1;  // each sign on its own
    members.clear();
    const std::int64_t size = fillCluster(
        seed, ++label, activity.grid.dims, offsets, labels, members,
        [&](std::int64_t j) { return isSupra(a[std::size_t(j)], s, positive, negative); });
    if (size < spec.minVoxels)
      for (const std::int64_t m : members) a[static_cast<std::size_t>(m)] = 0;
  }
  for (const std::int64_t i : supra) labels[static_cast<std::size_t>(i)] = 0;
}

RunClusters::RunClusters(const Grid& grid, double positive, double negative,
                         const ClusterSpec& spec)
    : dims_(grid.dims), positive_(positive), negative_(negative), spec_(spec) {
  for (auto& u : union_) u.assign(static_cast<std::size_t>(grid.voxelCount()), 0);
}

void RunClusters::add(const Volume& activity) {
  for (int s = 0; s < 2; ++s)
    for (std::size_t i = 0; i < activity.voxels.size(); ++i)
      union_[s][i] = union_[s][i] || isSupra(activity.voxels[i], s, positive_, negative_);
}

void RunClusters::finish() {
  for (auto& u : union_) {
    std::vector<std::uint8_t> keep;
    keptVoxels(u, dims_, spec_, keep);
    u = std::move(keep);
  }
}

void RunClusters::apply(Volume& activity) const {
  if (spec_.minVoxels <= 1) return;
  for (int s = 0; s < 2; ++s) clearUnkept(activity, s, positive_, negative_, union_[s]);
}

void removeSmallClusters(std::vector<Volume>& activity, double positive, double negative,
                         const ClusterSpec& spec) {
  if (spec.minVoxels <= 1 || activity.empty()) return;
  if (!spec.wholeRun) {
    for (Volume& v : activity) removeSmallClusters(v, positive, negative, spec);
    return;
  }
  RunClusters run(activity.front().grid, positive, negative, spec);
  for (const Volume& v : activity) run.add(v);
  run.finish();
  for (Volume& v : activity) run.apply(v);
}

void interpolateVolumes(const Volume& before, const Volume& after, double fraction, Volume& out) {
  out.grid = before.grid;
  out.voxels.resize(before.voxels.size());
  const auto f = static_cast<float>(fraction);
  for (std::size_t i = 0; i < before.voxels.size(); ++i)
    out.voxels[i] = before.voxels[i] + f * (after.voxels[i] - before.voxels[i]);
}

}  // namespace boldray
