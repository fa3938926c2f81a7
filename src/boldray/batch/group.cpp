#include "boldray/batch/group.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "boldray/engine/clusters.h"
#include "boldray/engine/session.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/io/png.h"
#include "boldray/model/glm.h"

namespace boldray::batch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SubjectMaps {
  std::string anatomy;       ///< the subject's first run's
  std::vector<Volume> runs;  ///< the first contrast's effect, per run
};

void writeMap(const std::string& path, const Volume& v, const std::string& what) {
  io::NiftiWriteSpec spec;
  spec.dims = {v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]};
  spec.datatype = io::DataType::Float32;
  spec.worldFromVoxel = v.grid.worldFromVoxel;
  spec.qformCode = spec.sformCode = v.grid.transformCode > 0 ? v.grid.transformCode : 1;
  spec.description = "boldray batch group " + what;
  io::writeNifti(path, spec,
                 std::span(reinterpret_cast<const std::uint8_t*>(v.voxels.data()),
                           v.voxels.size() * sizeof(float)));
}

}  // namespace

std::optional<GroupLevel> groupLevel(const std::vector<std::string>& records, const BatchLook& look,
                                     const std::string& outDir) {
  // Each modelled run's first effect map (the first one written), grouped by grid, by subject.
  std::vector<std::pair<Grid, std::map<std::string, SubjectMaps>>> grids;
  std::string contrast;
  for (const std::string& text : records) {
    const json r = json::parse(text);
    if (r.value("status", "") != "ok" || !r.contains("outputs")) continue;
    const json maps = r["outputs"].value("model", json::array());
    std::string effect;
    for (const json& m : maps)
      if (m.get<std::string>().ends_with("_stat-effect_statmap.nii.gz")) {
        effect = m;
        break;
      }
    if (effect.empty()) continue;
    const std::size_t at = effect.find("_contrast-");
    const std::string label = effect.substr(at + 10, effect.find("_stat-") - at - 10);
    if (contrast.empty()) contrast = label;
    if (label != contrast) continue;  // another design's first contrast
    Warnings ignored;
    Volume v =
        loadStructuralVolume(io::NiftiSource((fs::path(outDir) / effect).string()), ignored, {});
    auto grid = std::find_if(grids.begin(), grids.end(),
                             [&](const auto& g) { return g.first.matches(v.grid); });
    if (grid == grids.end()) grid = grids.insert(grids.end(), {v.grid, {}});
    SubjectMaps& subject = grid->second[r.value("subject", "")];
    if (subject.anatomy.empty()) subject.anatomy = r.value("anat", "");
    subject.runs.push_back(std::move(v));
  }
  const auto largest = std::max_element(
      grids.begin(), grids.end(),
      [](const auto& a, const auto& b) { return a.second.size() < b.second.size(); });
  if (largest == grids.end() || largest->second.size() < 3) return std::nullopt;
  const Grid& grid = largest->first;
  const auto n = double(largest->second.size());
  const auto voxels = std::size_t(grid.voxelCount());
  // Per voxel: the subjects' means (each the mean of its runs), where every subject has a fit.
  Volume mean, t, z;
  for (Volume* v : {&mean, &t, &z}) {
    v->grid = grid;
    v->voxels.assign(voxels, 0.0f);
  }
  std::vector<double> sum(voxels, 0), squares(voxels, 0);
  std::vector<int> present(voxels, 0);
  for (const auto& [id, subject] : largest->second)
    for (std::size_t i = 0; i < voxels; ++i) {
      double s = 0;
      bool all = true;
      for (const Volume& run : subject.runs) {
        s += run.voxels[i];
        all = all && run.voxels[i] != 0;
      }
      if (!all) continue;
      s /= double(subject.runs.size());
      sum[i] += s;
      squares[i] += s * s;
      ++present[i];
    }
  for (std::size_t i = 0; i < voxels; ++i) {
    if (present[i] != int(n)) continue;
    const double m = sum[i] / n;
    const double variance = std::max(0.0, (squares[i] - n * m * m) / (n - 1));
    mean.voxels[i] = float(m);
    if (!(variance > 0)) continue;
    const double tValue = m / std::sqrt(variance / n);
    t.voxels[i] = float(tValue);
    z.voxels[i] = float(model::zFromT(tValue, n - 1));
  }
  GroupLevel g;
  g.contrast = contrast;
  g.subjects = int(n);
  const fs::path dir = fs::path(outDir) / "group";
  fs::create_directories(dir);
  const std::pair<const char*, const Volume*> outputs[] = {{"effect", &mean}, {"t", &t}, {"z", &z}};
  for (const auto& [stat, v] : outputs) {
    const std::string name = "group_contrast-" + contrast + "_stat-" + stat + "_statmap.nii.gz";
    writeMap((dir / name).string(), *v, std::string(stat) + " of " + contrast);
    g.maps.push_back("group/" + name);
  }
  // The picture: z over the first subject's anatomy, as a statistical map (z 3.1).
  engine::LoadOptions load;
  load.anatPath = largest->second.begin()->second.anatomy;
  load.funcPath = (fs::path(outDir) / g.maps.back()).string();
  load.clusters.minVoxels = engine::kDefaultModelExtent;  // no single voxels in picture or table
  auto study = engine::Study::load(load);
  engine::RenderSession session(*study);
  session.set(look.appearance, look.view, RenderMode::Combined);
  Frame frame;
  session.render(frame);
  g.picture = "group/group_contrast-" + contrast + "_z.png";
  io::writePng((fs::path(outDir) / g.picture).string(), toRgb8(frame));
  const auto resources = study->makeScene(look.appearance, 0);
  const std::optional<LabelAtlas> atlas = reportAtlas();
  const engine::ClusterTable table =
      engine::clusterTable(*study, *resources, 0, atlas ? &*atlas : nullptr);
  json clusters = json::parse(engine::clusterTableJson(table));
  for (json& c : clusters["clusters"])  // the peak's p, on its sign's tail
    c["peak_p"] = model::pFromZ(std::abs(c["peak_value"].get<double>()));
  g.clustersJson = clusters.dump();
  std::size_t above = 0;
  for (float v : z.voxels) above += v > 3.1f;
  g.summary = "one-sample t over " + std::to_string(g.subjects) + " subjects' " + contrast +
              " effect maps (" + std::to_string(g.subjects - 1) +
              " degrees of freedom): " + std::to_string(above) + " voxels at z > 3.1, " +
              std::to_string(table.rows.size()) + " clusters";
  return g;
}

}  // namespace boldray::batch
