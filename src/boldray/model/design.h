#pragma once
// The first-level design matrix X of Y = Xβ + ε, as SPM and nilearn build it: a regressor per
// trial type (its events convolved with the HRF on an oversampled grid, sampled at the frame
// times; derivatives orthogonalized against it), the confounds, then the drift (a discrete cosine
// basis up to the high-pass cutoff, or polynomials) and a constant.

#include <cstdint>
#include <string>
#include <vector>

#include "boldray/model/events.h"
#include "boldray/model/hrf.h"

namespace boldray::model {

enum class Drift { Cosine, Polynomial, None };
const std::vector<std::string>& driftNames();  ///< "cosine", "polynomial", "none"
Drift driftFromName(const std::string& name);  ///< throws an Error listing the names

struct DesignSpec {
  Hrf hrf = Hrf::Spm;
  Drift drift = Drift::Cosine;
  double highPassHz = 1.0 / 128;  ///< cosine drift: periods longer than 1 / this (SPM's 128 s)
  int driftOrder = 1;             ///< polynomial drift: its order
  /// Where in each TR its volume was acquired, as a fraction (0: the start, nilearn's default;
  /// 0.5: the middle slice of a sequential acquisition).
  double sliceTimeRef = 0;
  int oversampling = 50;  ///< the convolution grid's steps per TR (nilearn's 50; nipy's 16)
  /// Events before the first frame by more than this many seconds still start the regressor at
  /// its beginning (nilearn's min_onset, −24 s).
  double minOnsetSeconds = -24;
  bool operator==(const DesignSpec&) const = default;
};

/// What a column of the design is.
enum class ColumnKind { Task, TaskDerivative, Confound, Drift, Constant };

struct DesignMatrix {
  std::int64_t rows = 0;  ///< time points
  std::vector<std::string> names;
  std::vector<ColumnKind> kinds;
  std::vector<std::vector<double>> columns;  ///< each of `rows` values
  std::vector<double> frameTimes;            ///< seconds, one a row

  std::size_t columnCount() const { return columns.size(); }
  /// The index of the column named `name`; throws an Error listing the names when there is none.
  std::size_t columnIndex(const std::string& name) const;
};

/// Named columns to add (confounds), each of the run's length.
struct Confounds {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
};

/// The frame times of a run: t · TR + sliceTimeRef · TR.
std::vector<double> frameTimes(std::int64_t timePoints, double trSeconds, double sliceTimeRef);

/// The design of a run of `timePoints` volumes `trSeconds` apart. Throws an Error for a TR that
/// is not positive, a run of fewer than 2 volumes, a cutoff above the Nyquist frequency, or
/// confounds of another length.
DesignMatrix makeDesign(const std::vector<Event>& events, std::int64_t timePoints, double trSeconds,
                        const DesignSpec& spec, const Confounds& confounds = {});

/// The task regressors of one trial type's events (1–3 columns, per the HRF), sampled at
/// `frameTimes`.
std::vector<std::vector<double>> taskRegressors(const std::vector<Event>& events,
                                                const std::vector<double>& frameTimes,
                                                double trSeconds, const DesignSpec& spec);

/// The drift columns (cosines or polynomials, then the constant) at `frameTimes`, with names.
Confounds driftColumns(const std::vector<double>& frameTimes, const DesignSpec& spec);

/// Writes the design as a TSV (a header of column names, a row per time point), atomically.
void writeDesignTsv(const std::string& path, const DesignMatrix& design);
/// The design as a picture shows it (the PNG beside the maps, the viewer's panel): per column,
/// each value over the column's largest |value| as a grey 0.5 + 0.5·v in [0, 1] (black −1,
/// white +1), as nilearn's plot_design_matrix scales it.
std::vector<std::vector<double>> designGreys(const DesignMatrix& design);

}  // namespace boldray::model
