#pragma once
// The flood fill behind every cluster rule (the size filter, `labelClusters`, the cluster
// table), so that all of them agree on what a cluster is.

#include <array>
#include <cstdint>
#include <vector>

namespace boldray {

/// The neighbour offsets of a connectivity: 6 (faces), 18 (and edges) or 26 (and corners).
/// Throws an Error for any other.
std::vector<std::array<int, 3>> neighbourOffsets(int connectivity);

/// Labels `label` the cluster of `seed`: the unlabelled voxels `inside(j)` says belong, reached
/// through `offsets` in a grid of `d` (x fastest). Appends them to `members` (its tail is the
/// fill's queue, so there is no recursion depth limit) and returns how many there are.
template <class Inside>
std::int64_t fillCluster(std::int64_t seed, std::int32_t label,
                         const std::array<std::int64_t, 3>& d,
                         const std::vector<std::array<int, 3>>& offsets,
                         std::vector<std::int32_t>& labels, std::vector<std::int64_t>& members,
                         Inside&& inside) {
  const std::size_t first = members.size();
  labels[static_cast<std::size_t>(seed)] = label;
  members.push_back(seed);
  for (std::size_t k = first; k < members.size(); ++k) {
    const std::int64_t i = members[k];
    const std::int64_t x = i % d[0], y = i / d[0] % d[1], z = i / (d[0] * d[1]);
    for (const auto& o : offsets) {
      const std::int64_t nx = x + o[0], ny = y + o[1], nz = z + o[2];
      if (nx < 0 || ny < 0 || nz < 0 || nx >= d[0] || ny >= d[1] || nz >= d[2]) continue;
      const std::int64_t j = nx + d[0] * (ny + d[1] * nz);
      if (!labels[static_cast<std::size_t>(j)] && inside(j)) {
        labels[static_cast<std::size_t>(j)] = label;
        members.push_back(j);
      }
    }
  }
  return static_cast<std::int64_t>(members.size() - first);
}

}  // namespace boldray
