#include "boldray/model/live_glm.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "boldray/util/error.h"

namespace boldray::model {
namespace {

using Matrix = Eigen::MatrixXd;

/// The design's task columns at `frames` frames (no drift: the constant only, left out).
DesignMatrix taskDesign(const LiveDesign& live, std::int64_t frames) {
  DesignSpec spec = live.spec;
  spec.drift = Drift::None;
  DesignMatrix d = makeDesign(live.events, frames, live.trSeconds, spec);
  while (!d.kinds.empty() && d.kinds.back() != ColumnKind::Task &&
         d.kinds.back() != ColumnKind::TaskDerivative) {
    d.names.pop_back();
    d.kinds.pop_back();
    d.columns.pop_back();
  }
  return d;
}

/// Legendre polynomials P1..P_order at u (P_{k+1} = ((2k + 1) u P_k − k P_{k−1}) / (k + 1)).
std::vector<double> legendre(double u, int order) {
  std::vector<double> p(std::size_t(order) + 1);
  p[0] = 1;
  if (order >= 1) p[1] = u;
  for (int k = 1; k < order; ++k)
    p[std::size_t(k) + 1] =
        ((2 * k + 1) * u * p[std::size_t(k)] - k * p[std::size_t(k) - 1]) / double(k + 1);
  return p;
}

/// The first frame past the run's last event (its end, at least 64 frames): the drift
/// polynomials' interval, so they stay well scaled over the run planned.
double horizonOf(const LiveDesign& live) {
  double end = 0;
  for (const Event& e : live.events) end = std::max(end, e.onsetSeconds + e.durationSeconds);
  return std::max(64.0, std::ceil(end / live.trSeconds));
}

/// The columns every live model's sums hold, with no rows yet.
DesignMatrix emptyRows(const LiveDesign& live, const DesignMatrix& tasks) {
  DesignMatrix d;
  d.names = tasks.names;
  d.kinds = tasks.kinds;
  for (const std::string& name : live.confoundNames) {
    d.names.push_back(name);
    d.kinds.push_back(ColumnKind::Confound);
  }
  for (int k = 1; k <= kMaxLiveDriftOrder; ++k) {
    d.names.push_back("drift_" + std::to_string(k));
    d.kinds.push_back(ColumnKind::Drift);
  }
  d.names.emplace_back("constant");
  d.kinds.push_back(ColumnKind::Constant);
  d.columns.resize(d.names.size());
  return d;
}

const LiveDesign& checked(const LiveDesign& live) {
  if (!(live.trSeconds > 0)) throw Error("a live model needs the run's TR (give --tr)");
  if (live.events.empty()) throw Error("no events: a live model needs at least one");
  return live;
}

}  // namespace

int liveDriftOrder(std::int64_t volumes, double trSeconds, const DesignSpec& spec) {
  const double cosines = std::floor(2 * double(volumes) * trSeconds * spec.highPassHz);
  return int(std::clamp(cosines, 1.0, double(kMaxLiveDriftOrder)));
}

LiveGlm::LiveGlm(LiveDesign design, std::vector<std::int64_t> voxels,
                 std::array<std::int64_t, 3> dims)
    : spec_(std::move(checked(design))),
      horizonVolumes_(horizonOf(spec_)),
      ahead_(taskDesign(spec_, std::int64_t(horizonVolumes_))),
      rows_(emptyRows(spec_, ahead_)),
      frameRows_(rows_),
      accumulator_(GlmAccumulator::growing(rows_, std::move(voxels), dims)) {
  taskColumns_ = ahead_.columnCount();
}

void LiveGlm::extendAhead(std::int64_t capacity) {
  DesignMatrix longer = taskDesign(spec_, capacity);
  if (hrfSuffixes(spec_.spec.hrf).size() > 1) {
    // The derivatives, orthogonalized over the longer run, are another combination of the
    // response and its derivatives than the sums hold: the longer columns are taken back to the
    // combination the frames made so far have (X_old = X_new K over those frames, exactly).
    const auto k = Eigen::Index(taskColumns_);
    const std::int64_t made = ahead_.rows;
    Matrix xNew(capacity, k), xOld(made, k);
    for (Eigen::Index c = 0; c < k; ++c) {
      for (std::int64_t t = 0; t < capacity; ++t)
        xNew(t, c) = longer.columns[std::size_t(c)][std::size_t(t)];
      for (std::int64_t t = 0; t < made; ++t)
        xOld(t, c) = ahead_.columns[std::size_t(c)][std::size_t(t)];
    }
    const Matrix top = xNew.topRows(made);
    const Matrix back = (top.transpose() * top).ldlt().solve(top.transpose() * xOld);
    const Matrix taken = xNew * back;
    for (Eigen::Index c = 0; c < k; ++c)
      for (std::int64_t t = 0; t < capacity; ++t)
        longer.columns[std::size_t(c)][std::size_t(t)] = taken(t, c);
  }
  // The frames already made keep their values (the sums hold them).
  for (std::size_t c = 0; c < taskColumns_; ++c)
    std::copy(ahead_.columns[c].begin(), ahead_.columns[c].end(), longer.columns[c].begin());
  ahead_ = std::move(longer);
}

std::size_t LiveGlm::regressors() const {
  return columnsAt(std::max<std::int64_t>(frames_, 1)).size();
}

std::vector<std::size_t> LiveGlm::columnsAt(std::int64_t n) const {
  const std::size_t confounds = spec_.confoundNames.size();
  const int order = liveDriftOrder(n, spec_.trSeconds, spec_.spec);
  std::vector<std::size_t> columns;
  for (std::size_t c = 0; c < taskColumns_ + confounds + std::size_t(order); ++c)
    columns.push_back(c);
  columns.push_back(rows_.columnCount() - 1);  // the constant
  return columns;
}

void LiveGlm::add(const float* volume, std::span<const double> confounds, bool censored) {
  if (confounds.size() != spec_.confoundNames.size())
    throw Error("a live model's volume has " + std::to_string(confounds.size()) +
                " confound values, the model " + std::to_string(spec_.confoundNames.size()));
  const std::int64_t t = frames_;
  if (t >= ahead_.rows) extendAhead(2 * ahead_.rows);
  std::vector<double> row;
  for (std::size_t c = 0; c < taskColumns_; ++c) row.push_back(ahead_.columns[c][std::size_t(t)]);
  row.insert(row.end(), confounds.begin(), confounds.end());
  const std::vector<double> drift =
      legendre(2 * double(t) / horizonVolumes_ - 1, kMaxLiveDriftOrder);
  row.insert(row.end(), drift.begin() + 1, drift.end());
  row.push_back(1.0);
  const double seconds = (double(t) + spec_.spec.sliceTimeRef) * spec_.trSeconds;
  for (DesignMatrix* d : {&frameRows_, &rows_}) {
    if (d == &rows_ && censored) continue;
    for (std::size_t c = 0; c < row.size(); ++c) d->columns[c].push_back(row[c]);
    d->frameTimes.push_back(seconds);
    ++d->rows;
  }
  ++frames_;
  if (censored) return;
  kept_.push_back(t);
  accumulator_.add(added(), volume);
}

bool LiveGlm::canFit() const {
  if (added() <= std::int64_t(regressors())) return false;
  // The fit's rows (another combination of an HRF's derivatives changes no rank).
  const std::vector<std::size_t> columns = columnsAt(frames_);
  Matrix x(added(), Eigen::Index(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c)
    for (std::int64_t t = 0; t < added(); ++t)
      x(t, Eigen::Index(c)) = rows_.columns[columns[c]][std::size_t(t)];
  Eigen::ColPivHouseholderQR<Matrix> qr(x);
  qr.setThreshold(1e-10);  // GlmAccumulator's rank test
  return qr.rank() == x.cols();
}

DesignMatrix LiveGlm::design() const {
  const std::int64_t n = frames_;
  DesignMatrix d;
  d.rows = n;
  d.frameTimes = frameRows_.frameTimes;
  const bool derivatives = hrfSuffixes(spec_.spec.hrf).size() > 1;
  const DesignMatrix tasks = derivatives && n >= 2 ? taskDesign(spec_, n) : DesignMatrix{};
  for (std::size_t c : columnsAt(n)) {
    d.names.push_back(frameRows_.names[c]);
    d.kinds.push_back(frameRows_.kinds[c]);
    d.columns.push_back(derivatives && c < taskColumns_ && n >= 2 ? tasks.columns[c]
                                                                  : frameRows_.columns[c]);
  }
  return d;
}

GlmFit LiveGlm::fit(NoiseModel noise, const ArEstimate& ar) const {
  const std::int64_t n = added();
  GlmFit fit = accumulator_.fitRows(noise, ar, columnsAt(frames_));
  if (hrfSuffixes(spec_.spec.hrf).size() == 1) return fit;
  // An HRF's derivatives are orthogonalized against its regressor over the run's frames, so
  // their combination changes as the run grows (their span does not): the fit is taken to the
  // n frames' columns X' = X M, β' = M⁻¹ β, (X'ᵀX')⁻¹ = M⁻¹ (XᵀX)⁻¹ M⁻ᵀ.
  const DesignMatrix offline = taskDesign(spec_, frames_);
  const auto k = Eigen::Index(taskColumns_);
  Matrix x(n, k), xOffline(n, k);
  for (Eigen::Index c = 0; c < k; ++c)
    for (std::int64_t t = 0; t < n; ++t) {
      x(t, c) = rows_.columns[std::size_t(c)][std::size_t(t)];
      xOffline(t, c) = offline.columns[std::size_t(c)][std::size_t(kept_[std::size_t(t)])];
    }
  const Matrix m = (x.transpose() * x).ldlt().solve(x.transpose() * xOffline);
  const auto p = Eigen::Index(fit.regressors);
  Matrix t = Matrix::Identity(p, p);
  t.topLeftCorner(k, k) = m.inverse();
  for (std::size_t v = 0; v < fit.voxels.size(); ++v) {
    Eigen::Map<Eigen::VectorXd> beta(&fit.beta[v * fit.regressors], p);
    beta = t * beta;
  }
  for (std::vector<double>& inverse : fit.inverseGram) {
    Eigen::Map<Matrix> g(inverse.data(), p, p);
    g = t * g * t.transpose();
  }
  return fit;
}

}  // namespace boldray::model
