#pragma once
// The first-level GLM of a run still being acquired (a live run, as OpenNFT and AFNI's real-time
// plugin fit one): each volume is added to every voxel's sufficient statistics as it arrives —
// one volume's work, whatever the run's length — and the model of the volumes so far can be
// fitted at any time.
//
// The design grows with the run. A task regressor's value at a frame depends on the events only,
// and a confound's (the realignment's motion) is given with its volume. The drift cannot be SPM's
// cosines: their values at every past frame change when the run grows, so their sums would have
// to be made again from the whole run. A polynomial's span does not change, so the drift is a
// polynomial whose order grows with the run: at n volumes, as many columns as SPM's cosine basis
// would have below the high-pass cutoff, floor(2 n TR / cutoff), at least 1 and at most
// kMaxLiveDriftOrder. The fit after n volumes is therefore `boldray glm --drift polynomial
// --drift-order liveDriftOrder(n)` of the same n volumes (the live sums hold Legendre
// polynomials over a fixed horizon: another basis of the same span, so the task columns' β,
// variance and z are the same).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "boldray/model/design.h"
#include "boldray/model/glm.h"

namespace boldray::model {

/// The largest drift order a live model fits (a 10-minute run at TR 2 s and SPM's 128 s cutoff
/// asks for 9 cosines).
inline constexpr int kMaxLiveDriftOrder = 10;

/// The drift order of a live model after `volumes` volumes: floor(2 · volumes · TR · highPassHz),
/// clamped to 1..kMaxLiveDriftOrder.
int liveDriftOrder(std::int64_t volumes, double trSeconds, const DesignSpec& spec);

/// What a live model fits besides the volumes.
struct LiveDesign {
  std::vector<Event> events;  ///< every event of the run (known before it starts)
  double trSeconds = 0;
  /// The HRF, the high-pass cutoff (for the drift's order), the slice time and the convolution's
  /// grid; its `drift` and `driftOrder` are the live model's own (polynomial, growing).
  DesignSpec spec;
  std::vector<std::string> confoundNames;  ///< columns given with each volume (none: none)
};

class LiveGlm {
 public:
  /// The sums are kept for `voxels` (indices into the run's grid, ascending); `dims`: the grid,
  /// for the residuals' smoothness ({0, 0, 0}: not measured). Throws an Error for no events or
  /// a TR that is not positive.
  LiveGlm(LiveDesign design, std::vector<std::int64_t> voxels,
          std::array<std::int64_t, 3> dims = {0, 0, 0});
  LiveGlm(const LiveGlm&) = delete;
  LiveGlm& operator=(const LiveGlm&) = delete;

  /// The next volume, as every voxel of the grid, and its confounds (one a confound name).
  /// `censored`: the volume is left out of the fit (its frame stays in the design: the task and
  /// drift of the frames after it are where they are); for OLS the fit is then exactly that of
  /// the other volumes, for AR(1) the volumes either side of it are taken as neighbours.
  void add(const float* volume, std::span<const double> confounds = {}, bool censored = false);
  /// The volumes in the fit (not censored).
  std::int64_t added() const { return accumulator_.added(); }
  /// Every volume given, censored or not: the design's rows.
  std::int64_t frames() const { return frames_; }
  const std::vector<std::int64_t>& voxels() const { return accumulator_.voxels(); }
  /// The regressors the model of the volumes so far has.
  std::size_t regressors() const;
  /// Whether the volumes so far can be fitted: more of them than regressors, and a design of
  /// full rank (a task's regressor is all zero until its first event has begun).
  bool canFit() const;

  /// The design of the volumes so far (every frame, censored ones too) as `makeDesign` makes it
  /// with polynomial drift of liveDriftOrder(frames()): the task columns, the confounds, the
  /// drift, the constant.
  DesignMatrix design() const;
  /// The model of the volumes so far, in design()'s columns. Throws an Error as
  /// GlmAccumulator::fitRows does.
  GlmFit fit(NoiseModel noise, const ArEstimate& ar = {}) const;

 private:
  LiveDesign spec_;
  std::size_t taskColumns_ = 0;
  double horizonVolumes_ = 0;  ///< the Legendre polynomials' interval: frames 0 to this
  /// The task regressors at the frames 0..capacity − 1 (made again, longer, when the run passes
  /// it; the frames made before keep their values).
  DesignMatrix ahead_;
  /// Every column the sums hold, a row per volume in the fit: the task columns, the confounds,
  /// Legendre polynomials 1..kMaxLiveDriftOrder, the constant; and the same with a row for
  /// every frame, and which frames the fit has.
  DesignMatrix rows_, frameRows_;
  std::vector<std::int64_t> kept_;
  std::int64_t frames_ = 0;
  GlmAccumulator accumulator_;
  /// The columns of rows_ the model of `n` volumes has.
  std::vector<std::size_t> columnsAt(std::int64_t n) const;
  void extendAhead(std::int64_t capacity);
};

}  // namespace boldray::model
