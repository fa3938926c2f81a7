#pragma once
// The clusters of one activity volume, as a table: what a user asks after seeing a blob in 3D —
// its sign, size, peak and centre. Labelling is `labelClusters` (activity.h), the rule the
// cluster-size filter uses, so the table and the picture agree on what a cluster is.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "boldray/util/math.h"
#include "boldray/volume/volume.h"

namespace boldray {

struct Cluster {
  int sign = 1;  ///< +1: activity ≥ the positive threshold; −1: ≤ −the negative threshold
  std::int64_t voxels = 0;
  double volumeMm3 = 0;
  double peakValue = 0;                     ///< the activity of largest magnitude, with its sign
  std::array<std::int64_t, 3> peakVoxel{};  ///< of the grid; ties: the first in x-fastest order
  Vec3 peakWorld;
  /// Mean world position of the cluster's voxel centres weighted by |activity| (scipy's
  /// `center_of_mass` of |activity| over the cluster, taken to world mm).
  Vec3 centreOfMassWorld;
};

/// The clusters of a grid's activity: `clusters` largest first (ties: larger |peak|, then the
/// earlier peak voxel), and `labels` one per voxel (x fastest): 1 + the index of its cluster,
/// 0 outside every cluster.
struct ClusterMap {
  std::vector<Cluster> clusters;
  std::vector<std::int32_t> labels;
};

/// Finds the clusters of `activity` (one value per voxel of `grid`, x fastest): each sign on
/// its own, voxels with activity ≥ `positiveThreshold` (and > 0) or ≤ −`negativeThreshold` (and
/// < 0) joined by `connectivity` (6, 18 or 26). An infinite threshold finds no cluster of that
/// sign. Clusters smaller than `minVoxels` are left out (and unlabelled).
ClusterMap findClusters(const Grid& grid, const std::function<double(std::int64_t)>& activity,
                        double positiveThreshold, double negativeThreshold, int connectivity,
                        std::int64_t minVoxels = 1);

}  // namespace boldray
