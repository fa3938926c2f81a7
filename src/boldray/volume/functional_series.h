#pragma once
// A 4D functional run: one Grid, many time points, held in one of the paper's two ways
// (Tables 1–2): all converted at load (preload) or converted when the time point changes
// (on demand).

#include <cstdint>
#include <list>
#include <span>
#include <string>
#include <vector>

#include "boldray/util/bulk_memory.h"
#include "boldray/volume/volume.h"

namespace boldray {

/// How the time points of a run are held in memory.
enum class TimePointStorage {
  /// Every time point in memory at load, with its empty-space cells. int16, uint8 and float32
  /// voxels (most BOLD runs) stay as the file has them, in host byte order: exact, no copy, and
  /// converting the one time point shown costs a fraction of a millisecond at a switch. Other
  /// types (float64, int32, ...) are held as float32, scaling applied.
  Preload,
  OnDemand,  ///< raw voxels kept; the current time point converted (and its cells built) on change
};

/// A functional series with its timing.
class FunctionalSeries {
 public:
  /// Reads a 3D or 4D NIfTI file (a 3D file is a run of one time point: a statistical map).
  static FunctionalSeries load(const io::NiftiSource& source, TimePointStorage storage,
                               Warnings& warnings, const io::ReadOptions& options = {});
  /// Wraps an image already read.
  FunctionalSeries(io::NiftiImage image, Grid grid, TimePointStorage storage);
  /// A run of no time points on `grid` that grows by `append` (a live run): float32 voxels in
  /// memory, as a preloaded float32 run holds them, with room for `expectedTimePoints` (the
  /// memory is reserved, not touched: a longer run moves its voxels once they pass it).
  static FunctionalSeries growing(const Grid& grid, double trSeconds,
                                  std::int64_t expectedTimePoints = 16);
  /// Appends a time point (float voxels on the run's grid; throws an Error for another grid).
  /// Not thread-safe against readers: the buffer may move.
  void append(const Volume& volume);

  const Grid& grid() const { return grid_; }
  std::int64_t timePoints() const { return timePoints_; }
  TimePointStorage storage() const { return storage_; }
  /// Seconds between time points (0 when the header does not say).
  double repetitionTimeSeconds() const { return trSeconds_; }
  /// Replaces the header's TR (a BIDS sidecar's RepetitionTime); positive.
  void setRepetitionTimeSeconds(double seconds) { trSeconds_ = seconds; }
  /// Time of time point `t`, in seconds from the first volume (toffset + t·TR).
  double timeOfSeconds(std::int64_t t) const { return toffsetSeconds_ + trSeconds_ * t; }

  /// Render-ready volume at time point `t` (0-based; throws when out of range), converted into
  /// a cache of recent time points: the reference stays valid until the next call with another
  /// `t`.
  const Volume& volumeAt(std::int64_t t);
  /// Bytes the cache of converted time points may hold (at least one time point is). Preloaded
  /// runs keep one: converting again costs a fraction of a millisecond.
  void setCacheBytes(std::int64_t bytes) { cacheBytes_ = bytes; }
  /// Value of voxel `index` (x fastest) at time point `t`, read without touching the on-demand
  /// cache, so another thread may call it while one renders. Both must be in range.
  float valueAt(std::int64_t t, std::int64_t index) const;
  /// A float copy of time point `t` (in range), made without touching the on-demand cache: safe
  /// from any thread.
  Volume convertedVolume(std::int64_t t) const;
  /// The same into `out`, reusing its buffer (a thread's scratch volume).
  void convertInto(std::int64_t t, Volume& out) const;
  /// One term of a weighted sum over time points.
  struct WeightedTime {
    std::int64_t time;
    double weight;
  };
  /// Σ weight·value(time) / Σ weight per voxel, into `out` (its buffer reused), summed in
  /// double in the order given: temporal smoothing without a converted copy of each time point.
  /// Safe from any thread; the times must be in range.
  void weightedSumInto(std::span<const WeightedTime> terms, Volume& out) const;
  /// Values of voxel `index` at every time point (a time course), as `valueAt`.
  std::vector<float> timeCourse(std::int64_t index) const;
  /// Voxel-wise mean of time points [first, first + count).
  Volume meanVolume(std::int64_t first, std::int64_t count);
  /// Moves the grid (e.g. to the paper's "fit" alignment); all time points follow.
  void setGrid(const Grid& grid);
  /// Bytes held for voxel data (raw or a gzip file's index, and the converted cache), for the
  /// memory report.
  std::int64_t heldBytes() const;

 private:
  io::NiftiImage raw_;  // as the file has them, or as float32 (see TimePointStorage::Preload)
  Grid grid_;
  TimePointStorage storage_;
  std::int64_t timePoints_ = 0;
  double trSeconds_ = 0, toffsetSeconds_ = 0;
  std::shared_ptr<BulkBytes> growingBytes_;  ///< a growing run's buffer (room for more)
  std::int64_t expectedTimePoints_ = 16;
  /// Replaces the voxels by float32 ones, scaling applied.
  void holdAsFloat32();
  /// The calling thread's buffer for an indexed run's bytes of a time point.
  static std::vector<std::uint8_t>& inflated();

  struct Cached {
    std::int64_t time;
    Volume volume;
  };
  std::list<Cached> cache_;  // most recently used first
  std::int64_t cacheBytes_ = 0;
};

}  // namespace boldray
