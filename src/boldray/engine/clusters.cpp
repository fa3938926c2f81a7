#include "boldray/engine/clusters.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

namespace boldray::engine {
namespace {

/// Where Debian's mricron-data puts its templates and atlases.
constexpr const char* kMricronTemplates = "/usr/share/mricron/templates";

struct KnownAtlas {
  const char* name;
  const char* image;
  const char* labels;
  const char* summary;
};
constexpr KnownAtlas kKnownAtlases[] = {
    {"aal", "aal.nii.gz", "aal.nii.txt", "AAL: 116 anatomical regions (MNI)"},
    {"aicha", "AICHAmc.nii.gz", "AICHAmc.nii.txt", "AICHA: 384 functional regions (MNI)"},
    {"jhu", "JHU-WhiteMatter-labels-1mm.nii.gz", "JHU-WhiteMatter-labels-1mm.nii.txt",
     "JHU: 48 white-matter tracts (MNI, 1 mm)"},
};

std::string atlasFolder() {
  const char* dir = std::getenv("BOLDRAY_ATLAS_DIR");
  return dir && *dir ? dir : kMricronTemplates;
}

/// A number for JSON: a finite value, else null (a hidden sign's infinite threshold).
nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json vec3Json(Vec3 v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}

}  // namespace

std::vector<InstalledAtlas> installedAtlases() {
  namespace fs = std::filesystem;
  const fs::path folder = atlasFolder();
  std::vector<InstalledAtlas> found;
  for (const KnownAtlas& a : kKnownAtlases) {
    std::error_code ec;
    if (fs::is_regular_file(folder / a.image, ec) && fs::is_regular_file(folder / a.labels, ec))
      found.push_back(
          {a.name, (folder / a.image).string(), (folder / a.labels).string(), a.summary});
  }
  return found;
}

LabelAtlas loadAtlas(const std::string& nameOrFile, const std::string& labelsPath,
                     Warnings& warnings) {
  const std::vector<InstalledAtlas> installed = installedAtlases();
  for (const InstalledAtlas& a : installed)
    if (a.name == nameOrFile)
      return loadLabelAtlas(a.name, a.image, labelsPath.empty() ? a.labels : labelsPath, warnings);
  if (nameOrFile.find('/') == std::string::npos && nameOrFile.find('.') == std::string::npos) {
    std::string names;
    for (const InstalledAtlas& a : installed) names += (names.empty() ? "" : ", ") + a.name;
    throw Error("--atlas " + nameOrFile + ": no such atlas installed (" +
                (names.empty() ? "none in " + atlasFolder() + "; install mricron-data"
                               : "installed: " + names) +
                "), and not a file");
  }
  return loadLabelAtlas(nameOrFile, nameOrFile, labelsPath, warnings);
}

ClusterTable clusterTable(const Study& study, const SceneResources& resources, double time,
                          const LabelAtlas* atlas) {
  return clusterTable(study, resources.scene.functional, resources.clustered.get(), time, atlas);
}

namespace {

/// The table's rows from `map`'s clusters, with the atlas regions each overlaps.
void labelClusters(ClusterTable& table, ClusterMap map, const LabelAtlas* atlas) {
  for (const Cluster& c : map.clusters) table.rows.push_back({c, "", {}});
  if (atlas) {
    table.atlas = atlas->name;
    // Each cluster voxel's centre looked up in the atlas, counted per label.
    std::vector<std::map<std::int64_t, std::int64_t>> counts(table.rows.size());
    const auto& d = table.grid.dims;
    for (std::size_t i = 0; i < map.labels.size(); ++i) {
      if (!map.labels[i]) continue;
      const auto n = static_cast<std::int64_t>(i);
      const Vec3 voxel{double(n % d[0]), double(n / d[0] % d[1]), double(n / (d[0] * d[1]))};
      ++counts[std::size_t(map.labels[i] - 1)]
              [atlas->labelAt(table.grid.worldFromVoxel.transformPoint(voxel))];
    }
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      ClusterRow& row = table.rows[k];
      row.peakLabel = atlas->nameOf(atlas->labelAt(row.cluster.peakWorld));
      for (const auto& [label, voxels] : counts[k])
        if (label != 0)
          row.regions.push_back({label, atlas->nameOf(label), voxels,
                                 100.0 * double(voxels) / double(row.cluster.voxels)});
      std::stable_sort(
          row.regions.begin(), row.regions.end(),
          [](const AtlasRegion& a, const AtlasRegion& b) { return a.voxels > b.voxels; });
    }
  }
  table.labels = std::make_shared<const std::vector<std::int32_t>>(std::move(map.labels));
}

}  // namespace

ClusterTable clusterTable(const Study& study, const FunctionalLayer& f,
                          const ClusteredActivity* clustered, double time,
                          const LabelAtlas* atlas) {
  if (!study.hasFunctional()) throw Error("clusters need a functional run (--func FILE)");
  ClusterTable table;
  const std::int64_t last = study.timePoints() - 1;
  const ModelPicture* model = time == kModelMapTime ? study.model() : nullptr;
  if (!model && !(time >= 0 && time <= double(last)))
    throw Error("--time: " + std::to_string(time) + " is outside 0.." + std::to_string(last));
  table.connectivity = study.options().clusters.connectivity;
  table.grid = study.data().functional->grid();
  ClusterMap map;
  if (model) {  // the voxels the model shows, already in clusters of its extent, by their z
    table.time = -1;
    table.statistic = "z";
    table.model = model->summary();
    table.positiveThreshold = model->zCutoff;
    table.negativeThreshold = std::numeric_limits<double>::infinity();
    table.minVoxels = model->extent;
    std::vector<float> z(std::size_t(table.grid.voxelCount()), 0.0f);
    for (std::int64_t k : model->shown) {
      const auto i = std::size_t(model->result->fit.voxels[std::size_t(k)]);
      z[i] = model->z.voxels[i];
    }
    map = findClusters(
        table.grid, [&](std::int64_t i) { return z[std::size_t(i)]; }, table.positiveThreshold,
        table.negativeThreshold, table.connectivity, 1);
  } else {
    table.time = std::clamp<std::int64_t>(std::llround(time), 0, last);
    table.positiveThreshold = f.threshold;
    // One map over |activity| judges both signs at its one threshold (as the picture does).
    table.negativeThreshold = f.negativeColormap ? f.negativeThreshold : f.threshold;
    table.minVoxels = std::max(1, study.options().clusters.minVoxels);
    const ActivityReader activity = study.activityReader(table.time, clustered);
    map = findClusters(
        table.grid, [&](std::int64_t i) { return activity(i); }, table.positiveThreshold,
        table.negativeThreshold, table.connectivity, table.minVoxels);
  }

  labelClusters(table, std::move(map), atlas);
  return table;
}

ClusterTable overlayClusterTable(const Study& study, const SceneResources& resources, int layer,
                                 const LabelAtlas* atlas) {
  const auto count = static_cast<int>(resources.scene.overlays.size());
  if (layer < 1 || layer > count)
    throw Error("--layer " + std::to_string(layer) + ": the picture has " + std::to_string(count) +
                " overlay layers (--overlay), numbered from 1");
  const OverlayLayer& o = resources.scene.overlays[static_cast<std::size_t>(layer - 1)];
  if (o.labels)
    throw Error("--layer " + std::to_string(layer) +
                ": a label image; its regions are not clusters of a map");
  const FunctionalLayer& f = o.map;
  const Volume& values = *f.difference;
  ClusterTable table;
  table.time = -1;
  table.statistic = "value";
  table.connectivity = study.options().clusters.connectivity;
  table.minVoxels = std::max(1, study.options().clusters.minVoxels);
  table.grid = values.grid;
  table.positiveThreshold = f.threshold;
  table.negativeThreshold = f.negativeColormap ? f.negativeThreshold : f.threshold;
  labelClusters(
      table,
      findClusters(
          table.grid, [&](std::int64_t i) { return values.voxels[std::size_t(i)]; },
          table.positiveThreshold, table.negativeThreshold, table.connectivity, table.minVoxels),
      atlas);
  return table;
}

std::string clusterTableJson(const ClusterTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const ClusterRow& r = table.rows[k];
    const Cluster& c = r.cluster;
    nlohmann::json regions = nlohmann::json::array();
    for (const AtlasRegion& a : r.regions)
      regions.push_back(
          {{"label", a.label}, {"name", a.name}, {"voxels", a.voxels}, {"percent", a.percent}});
    nlohmann::json row = {{"id", k + 1},
                          {"sign", c.sign > 0 ? "+" : "-"},
                          {"voxels", c.voxels},
                          {"volume_mm3", c.volumeMm3},
                          {"peak_value", c.peakValue},
                          {"peak_voxel", c.peakVoxel},
                          {"peak_mm", vec3Json(c.peakWorld)},
                          {"centre_of_mass_mm", vec3Json(c.centreOfMassWorld)}};
    if (table.statistic == "z") row["peak_p"] = model::pFromZ(c.peakValue);
    if (!table.atlas.empty()) {
      row["peak_label"] = r.peakLabel;
      row["regions"] = regions;
    }
    rows.push_back(row);
  }
  const nlohmann::json j = {
      {"time", table.time},
      {"statistic", table.statistic},
      {"model", table.model.empty() ? nlohmann::json(nullptr) : nlohmann::json(table.model)},
      {"positive_threshold", finiteOrNull(table.positiveThreshold)},
      {"negative_threshold", finiteOrNull(table.negativeThreshold)},
      {"connectivity", table.connectivity},
      {"min_voxels", table.minVoxels},
      {"atlas", table.atlas.empty() ? nlohmann::json(nullptr) : nlohmann::json(table.atlas)},
      {"clusters", rows}};
  return j.dump(2) + "\n";
}

std::string clusterTableTsv(const ClusterTable& table) {
  std::string out =
      "id\tsign\tvoxels\tvolume_mm3\tpeak_value\tpeak_x\tpeak_y\tpeak_z\tcom_x\tcom_y\tcom_z";
  if (!table.atlas.empty()) out += "\tpeak_label\tregions";
  out += "\n";
  char buffer[512];
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const ClusterRow& r = table.rows[k];
    const Cluster& c = r.cluster;
    std::snprintf(buffer, sizeof buffer,
                  "%zu\t%c\t%lld\t%.6g\t%.6g\t%.2f\t%.2f\t%.2f\t%.2f\t%.2f\t%.2f", k + 1,
                  c.sign > 0 ? '+' : '-', static_cast<long long>(c.voxels), c.volumeMm3,
                  c.peakValue, c.peakWorld.x, c.peakWorld.y, c.peakWorld.z, c.centreOfMassWorld.x,
                  c.centreOfMassWorld.y, c.centreOfMassWorld.z);
    out += buffer;
    if (!table.atlas.empty()) {
      out += "\t" + r.peakLabel + "\t";
      for (std::size_t i = 0; i < r.regions.size(); ++i) {
        std::snprintf(buffer, sizeof buffer, "%s%s %.1f%%", i ? "; " : "",
                      r.regions[i].name.c_str(), r.regions[i].percent);
        out += buffer;
      }
    }
    out += "\n";
  }
  return out;
}

}  // namespace boldray::engine
