#include "boldray/volume/cluster_table.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "boldray/volume/cluster_fill.h"

namespace boldray {
namespace {

/// Running sums of one labelled cluster.
struct Accumulator {
  std::int64_t voxels = 0;
  double peakMagnitude = -1, peakValue = 0;
  std::int64_t peakIndex = 0;
  double weight = 0;
  Vec3 weightedVoxel;  // Σ |a|·voxel, in voxel coordinates
};

std::array<std::int64_t, 3> voxelOf(std::int64_t i, const std::array<std::int64_t, 3>& d) {
  return {i % d[0], i / d[0] % d[1], i / (d[0] * d[1])};
}

Vec3 asVec3(const std::array<std::int64_t, 3>& v) {
  return {double(v[0]), double(v[1]), double(v[2])};
}

}  // namespace

ClusterMap findClusters(const Grid& grid, const std::function<double(std::int64_t)>& activity,
                        double positiveThreshold, double negativeThreshold, int connectivity,
                        std::int64_t minVoxels) {
  const auto& d = grid.dims;
  const auto n = static_cast<std::size_t>(grid.voxelCount());
  const std::vector<std::array<int, 3>> offsets = neighbourOffsets(connectivity);
  const Mat4& m = grid.worldFromVoxel;
  const Vec3 e0 = m.transformVector({1, 0, 0}), e1 = m.transformVector({0, 1, 0}),
             e2 = m.transformVector({0, 0, 1});
  const double voxelMm3 = std::abs(dot(e0, cross(e1, e2)));

  // Supra-threshold voxels are few: one pass finds them and their sign, and only they are
  // labelled. The per-voxel scratch is the thread's, reset where it was set, so that a table
  // made for every time point shown (the viewer's, playing) allocates none of the grid's size
  // but its labels.
  thread_local std::vector<std::int32_t> labels;  // all 0 between calls
  thread_local std::vector<std::int8_t> signs;    // likewise
  thread_local std::vector<std::int64_t> supra;
  if (labels.size() != n) {
    labels.assign(n, 0);
    signs.assign(n, 0);
  }
  supra.clear();
  struct Reset {  // even when `activity` throws
    ~Reset() {
      for (const std::int64_t i : supra) labels[std::size_t(i)] = signs[std::size_t(i)] = 0;
    }
  } reset;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = activity(static_cast<std::int64_t>(i));
    const int sign = a >= positiveThreshold && a > 0    ? 1
                     : a <= -negativeThreshold && a < 0 ? -1
                                                        : 0;
    if (!sign) continue;
    signs[i] = static_cast<std::int8_t>(sign);
    supra.push_back(static_cast<std::int64_t>(i));
  }

  std::vector<Cluster> clusters;
  std::vector<std::vector<std::int64_t>> members;  // per cluster: its voxels
  std::vector<std::int64_t> filled;
  std::int32_t label = 0;
  for (const std::int64_t seed : supra) {
    if (labels[std::size_t(seed)]) continue;
    const std::int8_t sign = signs[std::size_t(seed)];  // each sign on its own
    filled.clear();
    fillCluster(seed, ++label, d, offsets, labels, filled,
                [&](std::int64_t j) { return signs[std::size_t(j)] == sign; });
    if (std::int64_t(filled.size()) < std::max<std::int64_t>(minVoxels, 1)) continue;
    // In x-fastest order: the peak's tie rule, and the sums in the order of a scan.
    std::sort(filled.begin(), filled.end());
    Accumulator s;
    for (const std::int64_t i : filled) {
      const double value = activity(i), magnitude = std::abs(value);
      ++s.voxels;
      if (magnitude > s.peakMagnitude) {
        s.peakMagnitude = magnitude;
        s.peakValue = value;
        s.peakIndex = i;
      }
      s.weight += magnitude;
      s.weightedVoxel = s.weightedVoxel + magnitude * asVec3(voxelOf(i, d));
    }
    Cluster c;
    c.sign = sign;
    c.voxels = s.voxels;
    c.volumeMm3 = double(s.voxels) * voxelMm3;
    c.peakValue = s.peakValue;
    c.peakVoxel = voxelOf(s.peakIndex, d);
    c.peakWorld = m.transformPoint(asVec3(c.peakVoxel));
    c.centreOfMassWorld = m.transformPoint((1.0 / s.weight) * s.weightedVoxel);
    clusters.push_back(c);
    members.push_back(filled);
  }

  // Largest first; the labels follow the new order.
  std::vector<std::size_t> order(clusters.size());
  std::iota(order.begin(), order.end(), 0);
  auto peakIndex = [&](const Cluster& c) {
    return c.peakVoxel[0] + d[0] * (c.peakVoxel[1] + d[1] * c.peakVoxel[2]);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Cluster &x = clusters[a], &y = clusters[b];
    if (x.voxels != y.voxels) return x.voxels > y.voxels;
    if (std::abs(x.peakValue) != std::abs(y.peakValue))
      return std::abs(x.peakValue) > std::abs(y.peakValue);
    return peakIndex(x) < peakIndex(y);
  });
  ClusterMap out;
  out.labels.assign(n, 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    out.clusters.push_back(clusters[order[k]]);
    for (const std::int64_t i : members[order[k]])
      out.labels[std::size_t(i)] = static_cast<std::int32_t>(k + 1);
  }
  return out;
}

}  // namespace boldray
