#include "boldray/volume/cluster_table.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "boldray/volume/activity.h"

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
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) values[i] = activity(static_cast<std::int64_t>(i));
  const Mat4& m = grid.worldFromVoxel;
  const Vec3 e0 = m.transformVector({1, 0, 0}), e1 = m.transformVector({0, 1, 0}),
             e2 = m.transformVector({0, 0, 1});
  const double voxelMm3 = std::abs(dot(e0, cross(e1, e2)));

  std::vector<Cluster> clusters;
  std::vector<std::vector<std::int64_t>> members;  // per cluster: its voxels' labelled index
  std::vector<std::int32_t> signLabels, kept;
  std::vector<std::int32_t> combined(n, 0);
  std::vector<std::uint8_t> mask(n);
  for (const int sign : {1, -1}) {
    for (std::size_t i = 0; i < n; ++i) {
      const double a = values[i];
      mask[i] = sign > 0 ? a >= positiveThreshold && a > 0 : a <= -negativeThreshold && a < 0;
    }
    const std::vector<std::int64_t> sizes = labelClusters(mask, d, connectivity, signLabels);
    std::vector<Accumulator> sums(sizes.size());
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t label = signLabels[i];
      if (!label) continue;
      Accumulator& s = sums[static_cast<std::size_t>(label)];
      const double magnitude = std::abs(values[i]);
      ++s.voxels;
      if (magnitude > s.peakMagnitude) {
        s.peakMagnitude = magnitude;
        s.peakValue = values[i];
        s.peakIndex = static_cast<std::int64_t>(i);
      }
      s.weight += magnitude;
      s.weightedVoxel = s.weightedVoxel + magnitude * asVec3(voxelOf(std::int64_t(i), d));
    }
    // Labels of this sign that are kept, as 1 + their index in `clusters`.
    kept.assign(sizes.size(), 0);
    for (std::size_t label = 1; label < sizes.size(); ++label) {
      const Accumulator& s = sums[label];
      if (s.voxels < std::max<std::int64_t>(minVoxels, 1)) continue;
      Cluster c;
      c.sign = sign;
      c.voxels = s.voxels;
      c.volumeMm3 = double(s.voxels) * voxelMm3;
      c.peakValue = s.peakValue;
      c.peakVoxel = voxelOf(s.peakIndex, d);
      c.peakWorld = m.transformPoint(asVec3(c.peakVoxel));
      c.centreOfMassWorld = m.transformPoint((1.0 / s.weight) * s.weightedVoxel);
      clusters.push_back(c);
      kept[label] = static_cast<std::int32_t>(clusters.size());
    }
    for (std::size_t i = 0; i < n; ++i)
      if (signLabels[i] && kept[static_cast<std::size_t>(signLabels[i])])
        combined[i] = kept[static_cast<std::size_t>(signLabels[i])];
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
  std::vector<std::int32_t> newLabel(clusters.size() + 1, 0);
  ClusterMap out;
  for (std::size_t k = 0; k < order.size(); ++k) {
    out.clusters.push_back(clusters[order[k]]);
    newLabel[order[k] + 1] = static_cast<std::int32_t>(k + 1);
  }
  for (std::int32_t& label : combined) label = newLabel[static_cast<std::size_t>(label)];
  out.labels = std::move(combined);
  return out;
}

}  // namespace boldray
