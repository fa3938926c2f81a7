// The panel's cluster table: the clusters of the activity shown (engine/clusters.h) with their
// atlas labels, following the thresholds and the time point as they change; a row's click puts
// the crosshair on its peak, turns the 3D view to face it and outlines it in the slices.

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "panel_widgets.h"
#include "viewer_app.h"

namespace boldray::viewer {

void ViewerApp::setAtlas(const std::string& nameOrFile, const std::string& labelsPath) {
  clusterKey_.clear();
  if (nameOrFile.empty() || nameOrFile == "none") {
    atlas_.reset();
    atlasName_.clear();
    return;
  }
  Warnings warnings;
  atlas_ = std::make_shared<const LabelAtlas>(engine::loadAtlas(nameOrFile, labelsPath, warnings));
  atlasName_ = nameOrFile;
  warnings_.insert(warnings_.end(), warnings.begin(), warnings.end());
}

void ViewerApp::setAtlas(const std::string& nameOrFile) {
  setAtlas(nameOrFile, nameOrFile == options_.atlas ? options_.atlasLabels : "");
}

std::string ViewerApp::atlasLabelAt(Vec3 world) const {
  return atlas_ ? atlas_->nameOf(atlas_->labelAt(world)) : "";
}

void ViewerApp::updateClusterTable() {
  if (!controller_.session || !controller_.session->hasFunctional()) {
    clusterTable_.reset();
    return;
  }
  const auto clustered = controller_.session->clustered();
  const FunctionalLayer layer = activationLayer(controller_.settings, controller_.colormaps());
  char key[256];
  std::snprintf(key, sizeof key, "%p %lld %.17g %.17g %d %p %p",
                static_cast<const void*>(controller_.session.get()),
                static_cast<long long>(shownTimePoint(controller_.settings)), layer.threshold,
                layer.negativeColormap ? layer.negativeThreshold : -1.0,
                layer.negativeColormap != nullptr, static_cast<const void*>(clustered.get()),
                static_cast<const void*>(atlas_.get()));
  if (clusterKey_ == key) return;
  const auto start = std::chrono::steady_clock::now();
  clusterTable_ = std::make_shared<const engine::ClusterTable>(
      engine::clusterTable(*controller_.session->study, layer, clustered.get(),
                           double(shownTimePoint(controller_.settings)), atlas_.get()));
  clusterMs_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  clusterKey_ = key;
  selectedCluster_ = -1;  // the rows are new: a selection would point at another cluster
  sortClusterRows();
}

void ViewerApp::sortClusterRows() {
  clusterOrder_.clear();
  if (!clusterTable_) return;
  const auto& rows = clusterTable_->rows;
  for (std::size_t i = 0; i < rows.size(); ++i) clusterOrder_.push_back(i);
  const auto value = [&](std::size_t i) -> double {
    const Cluster& c = rows[i].cluster;
    switch (clusterSortColumn_) {
      case 1:
        return c.sign;
      case 2:
        return double(c.voxels);
      case 3:
        return std::abs(c.peakValue);
      default:
        return double(i);
    }
  };
  std::stable_sort(clusterOrder_.begin(), clusterOrder_.end(), [&](std::size_t a, std::size_t b) {
    if (clusterSortColumn_ == 5) {  // by label
      return clusterSortAscending_ ? rows[a].peakLabel < rows[b].peakLabel
                                   : rows[a].peakLabel > rows[b].peakLabel;
    }
    return clusterSortAscending_ ? value(a) < value(b) : value(a) > value(b);
  });
}

void ViewerApp::goToCluster(std::size_t row) {
  updateClusterTable();
  if (!clusterTable_ || row >= clusterTable_->rows.size()) throw Error("no such cluster");
  selectedCluster_ = static_cast<std::ptrdiff_t>(row);
  controller_.lookAt(clusterTable_->rows[row].cluster.peakWorld);
}

nlohmann::json ViewerApp::clusterState() const {
  nlohmann::json j = {{"atlas", atlasName_}, {"selected", selectedCluster_ + 1}};
  if (!clusterTable_) return j;
  j["count"] = clusterTable_->rows.size();
  j["time"] = clusterTable_->time;
  j["milliseconds"] = clusterMs_;
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < clusterTable_->rows.size() && i < 20; ++i) {
    const engine::ClusterRow& r = clusterTable_->rows[i];
    rows.push_back(
        {{"id", i + 1},
         {"sign", r.cluster.sign > 0 ? "+" : "-"},
         {"voxels", r.cluster.voxels},
         {"peak_mm", {r.cluster.peakWorld.x, r.cluster.peakWorld.y, r.cluster.peakWorld.z}},
         {"peak_label", r.peakLabel}});
  }
  j["rows"] = rows;
  return j;
}

void ViewerApp::drawClusterSection() {
  if (!controller_.session || !controller_.session->hasFunctional()) return;
  if (!ImGui::CollapsingHeader("Clusters", ImGuiTreeNodeFlags_DefaultOpen)) return;
  {  // the atlas: none, or an installed one (or the one given on the command line)
    std::vector<std::string> names{"none"};
    for (const engine::InstalledAtlas& a : engine::installedAtlases()) names.push_back(a.name);
    if (!atlasName_.empty() && std::find(names.begin(), names.end(), atlasName_) == names.end())
      names.push_back(atlasName_);
    const std::string current = atlasName_.empty() ? "none" : atlasName_;
    if (ImGui::BeginCombo("atlas", current.c_str())) {
      for (const std::string& n : names)
        if (ImGui::Selectable(n.c_str(), n == current) && n != current) {
          try {
            setAtlas(n, n == options_.atlas ? options_.atlasLabels : "");
          } catch (const std::exception& e) {
            error_ = e.what();
          }
        }
      ImGui::EndCombo();
    }
  }
  updateClusterTable();
  if (!clusterTable_) return;
  const auto& rows = clusterTable_->rows;
  ImGui::Text("%zu clusters, time point %lld (%.1f ms)", rows.size(),
              static_cast<long long>(clusterTable_->time), clusterMs_);
  constexpr ImGuiTableFlags kFlags = ImGuiTableFlags_Sortable | ImGuiTableFlags_RowBg |
                                     ImGuiTableFlags_ScrollY | ImGuiTableFlags_BordersInnerV |
                                     ImGuiTableFlags_SizingFixedFit;
  if (!ImGui::BeginTable("clusters", 6, kFlags, ImVec2(0, 200))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_DefaultSort);
  ImGui::TableSetupColumn("+/-");
  ImGui::TableSetupColumn("voxels", ImGuiTableColumnFlags_PreferSortDescending);
  ImGui::TableSetupColumn("peak", ImGuiTableColumnFlags_PreferSortDescending);
  ImGui::TableSetupColumn("x, y, z mm", ImGuiTableColumnFlags_NoSort);
  ImGui::TableSetupColumn("peak label", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableHeadersRow();
  if (ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs(); specs && specs->SpecsDirty) {
    if (specs->SpecsCount > 0) {
      clusterSortColumn_ = specs->Specs[0].ColumnIndex;
      clusterSortAscending_ = specs->Specs[0].SortDirection == ImGuiSortDirection_Ascending;
    }
    sortClusterRows();
    specs->SpecsDirty = false;
  }
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(clusterOrder_.size()));
  while (clipper.Step())
    for (int k = clipper.DisplayStart; k < clipper.DisplayEnd; ++k) {
      const std::size_t i = clusterOrder_[static_cast<std::size_t>(k)];
      const engine::ClusterRow& r = rows[i];
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      char id[32];
      std::snprintf(id, sizeof id, "%zu", i + 1);
      if (ImGui::Selectable(id, selectedCluster_ == std::ptrdiff_t(i),
                            ImGuiSelectableFlags_SpanAllColumns))
        goToCluster(i);
      ImGui::TableSetColumnIndex(1);
      ImGui::TextUnformatted(r.cluster.sign > 0 ? "+" : "-");
      ImGui::TableSetColumnIndex(2);
      ImGui::Text("%lld", static_cast<long long>(r.cluster.voxels));
      ImGui::TableSetColumnIndex(3);
      ImGui::Text("%.4g", r.cluster.peakValue);
      ImGui::TableSetColumnIndex(4);
      const auto mm = [](double v) { return std::round(v) + 0.0; };  // no "-0"
      ImGui::Text("%.0f, %.0f, %.0f", mm(r.cluster.peakWorld.x), mm(r.cluster.peakWorld.y),
                  mm(r.cluster.peakWorld.z));
      ImGui::TableSetColumnIndex(5);
      ImGui::TextUnformatted(r.peakLabel.c_str());
      if (!r.regions.empty() && ImGui::IsItemHovered()) {
        std::string regions;
        for (const engine::AtlasRegion& g : r.regions) {
          char line[160];
          std::snprintf(line, sizeof line, "%s %.0f%%\n", g.name.c_str(), g.percent);
          regions += line;
        }
        ImGui::SetTooltip("%s", regions.c_str());
      }
    }
  ImGui::EndTable();
}

}  // namespace boldray::viewer
