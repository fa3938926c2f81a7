#pragma once
// Small ImGui controls the panel files share.

#include <imgui.h>

#include <vector>

#include "boldray/appearance/colormap.h"

namespace boldray::viewer {

/// A slider over a double; returns true when it moved.
inline const ImVec4 kErrorColour(1.0f, 0.45f, 0.4f, 1.0f);
inline const ImVec4 kWarningColour(1.0f, 0.8f, 0.3f, 1.0f);

inline bool sliderDouble(const char* label, double& value, double lo, double hi, const char* format,
                         ImGuiSliderFlags flags = 0) {
  float f = static_cast<float>(value);
  if (!ImGui::SliderFloat(label, &f, static_cast<float>(lo), static_cast<float>(hi), format, flags))
    return false;
  value = f;
  return true;
}

/// A colour map chooser over `maps`; with `noneName`, index −1 offers "none". Returns true when
/// the choice changed.
inline bool colormapCombo(const char* label, int& index, const std::vector<Colormap>& maps,
                          const char* noneName = nullptr) {
  bool changed = false;
  const char* shown = index >= 0 ? maps[static_cast<std::size_t>(index)].name().c_str() : noneName;
  if (ImGui::BeginCombo(label, shown)) {
    if (noneName && ImGui::Selectable(noneName, index < 0)) index = -1, changed = true;
    for (std::size_t i = 0; i < maps.size(); ++i)
      if (ImGui::Selectable(maps[i].name().c_str(), int(i) == index))
        index = static_cast<int>(i), changed = true;
    ImGui::EndCombo();
  }
  return changed;
}

}  // namespace boldray::viewer
