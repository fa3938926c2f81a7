#pragma once
// Where the activity is: the clusters of the picture's activity (the shown time point at the
// scene's ± thresholds and the study's connectivity and cluster size) with their atlas labels —
// one table for `boldray clusters`, the viewer's cluster panel and Python.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boldray/engine/study.h"
#include "boldray/volume/cluster_table.h"
#include "boldray/volume/label_atlas.h"

namespace boldray::engine {

/// The atlases installed with Debian's mricron-data, by the names `--atlas` takes.
struct InstalledAtlas {
  std::string name;     ///< aal, aicha, jhu
  std::string image;    ///< its label image
  std::string labels;   ///< its label list
  std::string summary;  ///< what it labels
};
/// Those of the known atlases whose files are there (in $BOLDRAY_ATLAS_DIR when set, else
/// mricron-data's folder).
std::vector<InstalledAtlas> installedAtlases();

/// An atlas by name (`aal`, `aicha`, `jhu`) or by file (a label image; `labelsPath` its list,
/// else the one beside it). Throws Error naming the atlases installed for an unknown name.
LabelAtlas loadAtlas(const std::string& nameOrFile, const std::string& labelsPath,
                     Warnings& warnings);

/// One atlas region a cluster overlaps.
struct AtlasRegion {
  std::int64_t label = 0;
  std::string name;
  std::int64_t voxels = 0;  ///< the cluster's voxels whose centre has this label
  double percent = 0;       ///< of the cluster's voxels
};

/// A cluster with its atlas labels.
struct ClusterRow {
  Cluster cluster;
  std::string peakLabel;             ///< the atlas's name at the peak ("" outside every region)
  std::vector<AtlasRegion> regions;  ///< most overlapped first; label 0 (no region) left out
};

/// The cluster table of one picture.
struct ClusterTable {
  std::int64_t time = 0;  ///< the integer time point the activity is from; −1: a model's map
  /// What the peak values are: "activity", or "z" for a model's map (whose rows then have the
  /// peak's one-sided p, and whose thresholds are the smallest z shown).
  std::string statistic = "activity";
  std::string model;                                    ///< a model's map: its summary line
  double positiveThreshold = 0, negativeThreshold = 0;  ///< +inf: that sign is hidden
  int connectivity = 26;
  std::int64_t minVoxels = 1;
  std::string atlas;  ///< the atlas's name; "" without one
  std::vector<ClusterRow> rows;
  /// Per voxel of the run's grid (x fastest): 1 + the row of its cluster, 0 outside any.
  std::shared_ptr<const std::vector<std::int32_t>> labels;
  Grid grid;  ///< the run's grid the labels and voxels are on
};

/// The clusters of `resources`' scene at integer time point `time` (a fraction is rounded;
/// kModelMapTime: a model's clusters, of its z at the voxels it shows):
/// the activity as shown — filtered by the study's cluster size when it has one — at the
/// scene's thresholds (one map over |activity| judges both signs at its one threshold; a hidden
/// sign has none). Needs a functional run. Labels from `atlas` when given.
ClusterTable clusterTable(const Study& study, const SceneResources& resources, double time,
                          const LabelAtlas* atlas);
/// The same for a layer's thresholds (a viewer's settings) and the clusters it shows.
ClusterTable clusterTable(const Study& study, const FunctionalLayer& thresholds,
                          const ClusteredActivity* clustered, double time, const LabelAtlas* atlas);

/// The clusters of overlay layer `layer` (1: the first `--overlay`) of `resources`' scene: its
/// map's values at its thresholds, on its own grid, with the study's cluster size and
/// connectivity (statistic "value", time −1). Throws Error for a layer that is not there or is a
/// label image.
ClusterTable overlayClusterTable(const Study& study, const SceneResources& resources, int layer,
                                 const LabelAtlas* atlas);

/// The table as JSON (numbers at full precision) and as tab-separated text with a header line
/// (one row per cluster; regions as "NAME PERCENT%" joined by "; ").
std::string clusterTableJson(const ClusterTable& table);
std::string clusterTableTsv(const ClusterTable& table);

}  // namespace boldray::engine
