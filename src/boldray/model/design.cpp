#include "boldray/model/design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "boldray/io/file_bytes.h"

namespace boldray::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Each column made orthogonal to the ones before it (the residual of its least-squares fit on
/// them), as nilearn's `_orthogonalize` does: the derivatives then take only what the response
/// itself cannot explain.
void orthogonalize(std::vector<std::vector<double>>& columns) {
  std::vector<std::vector<double>> basis;  // orthonormal, spanning the columns so far
  for (std::vector<double>& c : columns) {
    if (!basis.empty())
      for (const std::vector<double>& b : basis) {
        const double d = std::inner_product(c.begin(), c.end(), b.begin(), 0.0);
        for (std::size_t i = 0; i < c.size(); ++i) c[i] -= d * b[i];
      }
    const double norm = std::sqrt(std::inner_product(c.begin(), c.end(), c.begin(), 0.0));
    if (norm > 1e-12) {
      std::vector<double> b = c;
      for (double& x : b) x /= norm;
      basis.push_back(std::move(b));
    }
  }
}

/// Linear interpolation of (x, y) at `at` (x increasing; `at` within it).
std::vector<double> interpolate(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& at) {
  std::vector<double> out(at.size());
  for (std::size_t k = 0; k < at.size(); ++k) {
    const auto hi = std::upper_bound(x.begin(), x.end(), at[k]);
    if (hi == x.begin()) {
      out[k] = y.front();
    } else if (hi == x.end()) {
      out[k] = y.back();
    } else {
      const auto j = static_cast<std::size_t>(hi - x.begin());
      const double w = (at[k] - x[j - 1]) / (x[j] - x[j - 1]);
      out[k] = y[j - 1] + w * (y[j] - y[j - 1]);
    }
  }
  return out;
}

}  // namespace

const std::vector<std::string>& driftNames() {
  static const std::vector<std::string> names = {"cosine", "polynomial", "none"};
  return names;
}

Drift driftFromName(const std::string& name) {
  for (std::size_t i = 0; i < driftNames().size(); ++i)
    if (driftNames()[i] == name) return static_cast<Drift>(i);
  throw Error("--drift '" + name + "': unknown (cosine, polynomial, none)");
}

std::size_t DesignMatrix::columnIndex(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error("'" + name + "' is not a column of the design (" + list + ")");
}

std::vector<double> frameTimes(std::int64_t n, double tr, double sliceTimeRef) {
  std::vector<double> times(static_cast<std::size_t>(std::max<std::int64_t>(n, 0)));
  for (std::size_t t = 0; t < times.size(); ++t) times[t] = (double(t) + sliceTimeRef) * tr;
  return times;
}

std::vector<std::vector<double>> taskRegressors(const std::vector<Event>& events,
                                                const std::vector<double>& frames, double tr,
                                                const DesignSpec& spec) {
  // The oversampled grid, as nilearn's `_sample_condition` lays it: from `minOnsetSeconds`
  // before the first frame to one TR after the last, `oversampling` points a TR.
  const auto n = static_cast<double>(frames.size());
  const double first = frames.front(), last = frames.back();
  const double end = last * (1 + 1 / (n - 1));
  const double points =
      (n - 1) / (last - first) * (end - first - spec.minOnsetSeconds) * spec.oversampling + 1;
  const auto count = static_cast<std::size_t>(std::llround(points));
  std::vector<double> grid(count);
  const double start = first + spec.minOnsetSeconds;
  // As numpy's linspace computes it (i · step + start, the last point the end itself): an
  // onset on a grid point then falls on the same side of it as in nilearn.
  const double step = count > 1 ? (end - start) / double(count - 1) : 0;
  for (std::size_t i = 0; i < count; ++i) grid[i] = double(i) * step + start;
  if (count > 1) grid[count - 1] = end;
  // Boxcars: +amplitude at each onset, −amplitude at its end (one step later for an event of no
  // duration), summed.
  std::vector<double> boxcar(count, 0.0);
  const auto at = [&](double t) {
    return std::min<std::size_t>(
        static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), t) - grid.begin()),
        count - 1);
  };
  for (const Event& e : events) {
    const std::size_t on = at(e.onsetSeconds);
    std::size_t off = at(e.onsetSeconds + e.durationSeconds);
    if (off == on && off < count - 1) ++off;
    boxcar[on] += e.amplitude;
    boxcar[off] -= e.amplitude;
  }
  std::partial_sum(boxcar.begin(), boxcar.end(), boxcar.begin());
  std::vector<std::vector<double>> columns;
  for (const std::vector<double>& kernel : hrfKernels(spec.hrf, tr, spec.oversampling)) {
    std::vector<double> convolved(count, 0.0);  // the convolution's first `count` points
    for (std::size_t i = 0; i < count; ++i) {
      if (boxcar[i] == 0) continue;
      const std::size_t m = std::min(kernel.size(), count - i);
      for (std::size_t j = 0; j < m; ++j) convolved[i + j] += boxcar[i] * kernel[j];
    }
    columns.push_back(interpolate(grid, convolved, frames));
  }
  orthogonalize(columns);
  return columns;
}

Confounds driftColumns(const std::vector<double>& frames, const DesignSpec& spec) {
  Confounds drift;
  const std::size_t n = frames.size();
  if (spec.drift == Drift::Cosine) {
    // SPM's and nilearn's discrete cosine basis: every DCT-II column whose period is longer
    // than the cutoff's.
    const double dt = (frames.back() - frames.front()) / double(n - 1);
    if (spec.highPassHz * dt >= 0.5)
      throw Error("--high-pass " + std::to_string(spec.highPassHz) +
                  " Hz: above the run's Nyquist frequency (" + std::to_string(0.5 / dt) + " Hz)");
    const auto order = std::min<std::size_t>(
        n - 1, static_cast<std::size_t>(std::floor(2 * double(n) * spec.highPassHz * dt)));
    for (std::size_t k = 1; k <= order; ++k) {
      std::vector<double> c(n);
      for (std::size_t t = 0; t < n; ++t)
        c[t] =
            std::sqrt(2.0 / double(n)) * std::cos(kPi / double(n) * (double(t) + 0.5) * double(k));
      char name[32];
      std::snprintf(name, sizeof name, "cosine%02zu", k);
      drift.names.emplace_back(name);
      drift.columns.push_back(std::move(c));
    }
  } else if (spec.drift == Drift::Polynomial) {
    // (t / tmax)^k, orthogonalized in order (the constant first, then moved last).
    std::vector<std::vector<double>> powers;
    const double tmax = frames.back();
    for (int k = 0; k <= spec.driftOrder; ++k) {
      std::vector<double> p(n);
      for (std::size_t t = 0; t < n; ++t) p[t] = std::pow(frames[t] / tmax, k);
      powers.push_back(std::move(p));
    }
    orthogonalize(powers);
    for (int k = 1; k <= spec.driftOrder; ++k) {
      drift.names.push_back("drift_" + std::to_string(k));
      drift.columns.push_back(std::move(powers[static_cast<std::size_t>(k)]));
    }
  }
  drift.names.emplace_back("constant");
  drift.columns.emplace_back(n, 1.0);
  return drift;
}

DesignMatrix makeDesign(const std::vector<Event>& events, std::int64_t timePoints, double tr,
                        const DesignSpec& spec, const Confounds& confounds) {
  if (!(tr > 0)) throw Error("the run has no TR (give --tr): the model needs the frame times");
  if (timePoints < 2) throw Error("a model needs a run of 2 volumes or more");
  if (spec.oversampling < 1) throw Error("--oversampling must be 1 or more");
  if (events.empty()) throw Error("no events: a model needs at least one");
  DesignMatrix d;
  d.rows = timePoints;
  d.frameTimes = frameTimes(timePoints, tr, spec.sliceTimeRef);
  for (const std::string& type : trialTypes(events)) {
    std::vector<Event> ofType;
    for (const Event& e : events)
      if (e.trialType == type) ofType.push_back(e);
    const std::vector<std::string> suffixes = hrfSuffixes(spec.hrf);
    std::vector<std::vector<double>> columns = taskRegressors(ofType, d.frameTimes, tr, spec);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      d.names.push_back(type + suffixes[k]);
      d.kinds.push_back(k == 0 ? ColumnKind::Task : ColumnKind::TaskDerivative);
      d.columns.push_back(std::move(columns[k]));
    }
  }
  for (std::size_t c = 0; c < confounds.columns.size(); ++c) {
    if (confounds.columns[c].size() != static_cast<std::size_t>(timePoints))
      throw Error("confound '" + confounds.names[c] + "' has " +
                  std::to_string(confounds.columns[c].size()) + " rows, the run " +
                  std::to_string(timePoints) + " time points");
    d.names.push_back(confounds.names[c]);
    d.kinds.push_back(ColumnKind::Confound);
    d.columns.push_back(confounds.columns[c]);
  }
  Confounds drift = driftColumns(d.frameTimes, spec);
  for (std::size_t c = 0; c < drift.columns.size(); ++c) {
    d.names.push_back(drift.names[c]);
    d.kinds.push_back(c + 1 == drift.columns.size() ? ColumnKind::Constant : ColumnKind::Drift);
    d.columns.push_back(std::move(drift.columns[c]));
  }
  return d;
}

std::vector<std::vector<double>> designGreys(const DesignMatrix& design) {
  std::vector<std::vector<double>> greys;
  for (const std::vector<double>& column : design.columns) {
    double peak = 0;
    for (double v : column) peak = std::max(peak, std::abs(v));
    std::vector<double>& g = greys.emplace_back();
    for (double v : column) g.push_back(0.5 + 0.5 * (peak > 0 ? v / peak : 0));
  }
  return greys;
}

void writeDesignTsv(const std::string& path, const DesignMatrix& design) {
  std::string text;
  for (std::size_t c = 0; c < design.names.size(); ++c) text += (c ? "\t" : "") + design.names[c];
  text += '\n';
  char cell[40];
  for (std::int64_t t = 0; t < design.rows; ++t) {
    for (std::size_t c = 0; c < design.columns.size(); ++c) {
      std::snprintf(cell, sizeof cell, "%s%.10g", c ? "\t" : "",
                    design.columns[c][static_cast<std::size_t>(t)]);
      text += cell;
    }
    text += '\n';
  }
  io::writeFileAtomically(path, text);
}

}  // namespace boldray::model
