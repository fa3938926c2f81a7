// The panel's layer list: overlay layers over the anatomy and the run (--overlay), the last on
// top — add one by its file and keys, show or hide, reorder, edit its keys, remove — and
// show-through. Each change is the controller's (checked there: a bad file or key changes
// nothing and says why).

#include <imgui.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "boldray/engine/overlays.h"
#include "viewer_app.h"

namespace boldray::viewer {

void ViewerApp::drawLayerSection() {
  if (!ImGui::CollapsingHeader("Layers", ImGuiTreeNodeFlags_DefaultOpen)) return;
  std::vector<ViewLayer>& layers = controller_.settings.layers;
  const auto act = [&](auto&& f) {
    try {
      f();
      layerError_.clear();
    } catch (const std::exception& e) {
      layerError_ = e.what();
    }
  };
  // The top of the list is drawn on top: shown first, as FSLeyes and NiiVue list layers.
  for (std::size_t k = layers.size(); k-- > 0;) {
    ImGui::PushID(static_cast<int>(k));
    ViewLayer& layer = layers[k];
    bool visible = layer.visible;
    if (ImGui::Checkbox("##shown", &visible)) act([&] { controller_.showLayer(k, visible); });
    ImGui::SameLine();
    const std::string name = std::filesystem::path(layer.options.path).filename().string();
    ImGui::Text("%zu %s", k + 1, name.c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", layer.options.path.c_str());
    ImGui::SameLine();
    if (ImGui::SmallButton("up")) act([&] { controller_.moveLayer(k, 1); });
    ImGui::SameLine();
    if (ImGui::SmallButton("down")) act([&] { controller_.moveLayer(k, -1); });
    ImGui::SameLine();
    const bool remove = ImGui::SmallButton("x");
    const std::string text = engine::overlayText(layer.options);
    const auto colon =
        text.size() > layer.options.path.size() ? layer.options.path.size() + 1 : text.size();
    char keys[256];
    std::snprintf(keys, sizeof keys, "%s", text.substr(colon).c_str());
    if (ImGui::InputText("keys", keys, sizeof keys, ImGuiInputTextFlags_EnterReturnsTrue))
      act([&] { controller_.setLayerKeys(k, keys); });
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "A map: cmap=viridis, neg-cmap, threshold=3.1, neg-threshold, opacity=0.6,\n"
          "sign=positive, threshold-mode=transparent, blend=over|add|max.\n"
          "A label image: labels (every one) or labels=NAME,NAME; outline. Enter to apply.");
    ImGui::PopID();
    if (remove) {
      act([&] { controller_.removeLayer(k); });
      break;  // the list changed under the loop
    }
  }
  ImGui::InputText("file", layerText_, sizeof layerText_);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "FILE[:key=value,...] as --overlay takes it, e.g. zstat1.nii.gz:cmap=viridis\n"
        "or aal.nii.gz:labels=Precentral_L,outline");
  ImGui::SameLine();
  if (ImGui::Button("Add layer") && layerText_[0])
    act([&] {
      controller_.addLayer(layerText_);
      layerText_[0] = 0;
    });
  if (!layerError_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", layerError_.c_str());
  if (controller_.session->hasFunctional()) {
    float depth = static_cast<float>(controller_.settings.showThroughMm);
    if (ImGui::SliderFloat("show-through", &depth, 0, 80, depth > 0 ? "%.0f mm" : "off")) {
      controller_.settings.showThroughMm = depth < 0.5f ? 0 : depth;
      controller_.noteChange();
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Activation seen through an opaque anatomy (shading, opacity 0.3): the cortex in\n"
          "front of activity at most this deep is veiled, more thickly the deeper it lies");
  }
}

}  // namespace boldray::viewer
