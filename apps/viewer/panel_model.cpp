// The panel's model section (`--glm`): the regressors and the design as a picture, and what of
// the fit is shown — contrast, height threshold (z, p, FDR q, Bonferroni) and cluster extent —
// changed without fitting again (the render worker redraws the map from the kept fit).

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "boldray/model/design.h"
#include "panel_widgets.h"
#include "viewer_app.h"

namespace boldray::viewer {
namespace {

/// The design matrix as FSL's and nilearn's pictures draw it: a column per regressor, a row
/// per volume, from the top.
void drawDesign(const model::DesignMatrix& design, float width) {
  const std::vector<std::vector<double>> greys = model::designGreys(design);
  const int columns = int(greys.size()), rows = int(design.rows);
  if (columns == 0 || rows == 0) return;
  const float cell = std::min(24.0f, width / float(columns));
  const float height = std::min(220.0f, std::max(60.0f, float(rows)));
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (int c = 0; c < columns; ++c)
    for (int t = 0; t < rows; ++t) {
      const auto g = static_cast<int>(255 * greys[std::size_t(c)][std::size_t(t)]);
      const float y0 = origin.y + height * float(t) / float(rows);
      const float y1 = origin.y + height * float(t + 1) / float(rows);
      draw->AddRectFilled(ImVec2(origin.x + cell * float(c), y0),
                          ImVec2(origin.x + cell * float(c + 1), std::max(y1, y0 + 1)),
                          IM_COL32(g, g, g, 255));
    }
  ImGui::Dummy(ImVec2(cell * float(columns), height));
  if (ImGui::IsItemHovered()) {
    const float x = ImGui::GetIO().MousePos.x - origin.x;
    const int c = std::clamp(int(x / cell), 0, columns - 1);
    ImGui::SetTooltip("%s (column %d of %d; black -1, white +1 of its largest value)",
                      design.names[std::size_t(c)].c_str(), c + 1, columns);
  }
}

}  // namespace

void ViewerApp::drawModelSection() {
  const std::shared_ptr<const engine::ModelPicture> model =
      controller_.session->study->sharedModel();
  if (!model || !ImGui::CollapsingHeader("Model", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const model::DesignMatrix& design = model->result->design;
  std::string regressors;
  for (const std::string& n : design.names) regressors += (regressors.empty() ? "" : ", ") + n;
  ImGui::TextWrapped("regressors: %s", regressors.c_str());
  drawDesign(design, ImGui::GetContentRegionAvail().x);

  engine::ModelShown shown = controller_.settings.modelShown;
  bool changed = false;
  if (modelContrastText_.empty())
    modelContrastText_ = shown.contrast.empty() ? model->contrast().expression : shown.contrast;
  char text[256];
  std::snprintf(text, sizeof text, "%s", modelContrastText_.c_str());
  if (ImGui::InputText("contrast", text, sizeof text, ImGuiInputTextFlags_EnterReturnsTrue)) {
    shown.contrast = text;
    changed = true;
  }
  modelContrastText_ = text;
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Over the regressors' names: motor, faces-houses, 0.5*a+0.5*b; an F contrast's\n"
        "rows joined by ; (faces;houses). Enter to show it.");
  const char* controls[] = {"z", "p (uncorrected)", "FDR q", "Bonferroni p"};
  int control = static_cast<int>(shown.height.control);
  if (ImGui::Combo("threshold", &control, controls, IM_ARRAYSIZE(controls))) {
    shown.height.control = static_cast<model::HeightControl>(control);
    shown.height.value = shown.height.control == model::HeightControl::Z   ? 3.1
                         : shown.height.control == model::HeightControl::P ? 0.001
                                                                           : 0.05;
    changed = true;
  }
  double value = shown.height.value;
  if (ImGui::InputDouble("value", &value, 0, 0, "%.4g", ImGuiInputTextFlags_EnterReturnsTrue)) {
    shown.height.value = value;
    changed = true;
  }
  int extent = shown.extent;
  if (ImGui::InputInt("extent (voxels)", &extent, 1, 10, ImGuiInputTextFlags_EnterReturnsTrue)) {
    shown.extent = std::max(0, extent);
    changed = true;
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Smaller clusters are dropped; 0: from the data's smoothness (random field\n"
        "theory, family-wise p 0.05), at least 4.");
  if (changed) {
    try {
      controller_.showModel(shown);
      modelError_.clear();
    } catch (const std::exception& e) {
      modelError_ = e.what();
    }
  }
  if (!modelError_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kErrorColour);
    ImGui::TextWrapped("%s", modelError_.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::TextWrapped("%s", model->summary().c_str());
}

}  // namespace boldray::viewer
