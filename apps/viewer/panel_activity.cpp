// The panel's activity controls: ± activation, how activity is computed (applied by reloading
// in the background), and clip planes.

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "panel_widgets.h"
#include "viewer_app.h"

namespace boldray::viewer {

void ViewerApp::drawActivationSection() {
  if (!ImGui::CollapsingHeader("Activation", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ViewSettings& s = controller_.settings;
  const double top = std::max({s.maxMagnitude, s.threshold, s.negativeThreshold}) * 2;
  const bool plusMinus = s.negativeColormap >= 0;
  bool changed = false;
  if (plusMinus) changed |= ImGui::Checkbox("positive", &s.showPositive);
  if (plusMinus) ImGui::SameLine();
  ImGui::SetNextItemWidth(plusMinus ? ImGui::CalcItemWidth() - 80 : ImGui::CalcItemWidth());
  changed |= sliderDouble(plusMinus ? "threshold +" : "threshold |a|", s.threshold, 0, top, "%.4g");
  changed |= colormapCombo(plusMinus ? "map +" : "colour map", s.functionalColormap,
                           controller_.colormaps(), nullptr);
  if (plusMinus) {
    changed |= ImGui::Checkbox("negative", &s.showNegative);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(ImGui::CalcItemWidth() - 80);
    changed |= sliderDouble("threshold -", s.negativeThreshold, 0, top, "%.4g");
  }
  if (colormapCombo("map -", s.negativeColormap, controller_.colormaps(),
                    "none: one map over |a|")) {
    changed = true;
    if (s.negativeColormap >= 0 && s.negativeThreshold <= 0) s.negativeThreshold = s.threshold;
  }
  changed |= ImGui::Checkbox("transparent threshold", &s.transparentThreshold);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Highlight, don't hide: activity below the threshold fades out smoothly\n"
        "(to nothing at the floor), and the slices outline what is above it.");
  if (s.transparentThreshold) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(ImGui::CalcItemWidth() - 150);
    changed |= sliderDouble("floor", s.transparentFloor, 0, 0.99, "%.2f");
  }
  if (controller_.session->data().opacityMap) {  // dual coding: opacity from the map's magnitude
    changed |= sliderDouble("opacity from |map|", s.opacityLow, 0, s.opacityHigh, "%.3g");
    if (sliderDouble("full opacity at |map|", s.opacityHigh, s.opacityLow + 1e-3,
                     std::max(10.0, 2 * s.opacityHigh), "%.3g"))
      changed = true;
  }
  if (sliderDouble("full colour at", s.maxMagnitude, top / 200, top, "%.4g") && s.maxMagnitude > 0)
    changed = true;
  float opacity = static_cast<float>(s.functionalOpacity);
  if (ImGui::SliderFloat("opacity##activation", &opacity, 0.001f, 1, "%.3f",
                         ImGuiSliderFlags_Logarithmic))
    s.functionalOpacity = opacity, changed = true;
  changed |= ImGui::Checkbox("maximum intensity projection", &s.maximumProjection);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Show the strongest activity along each ray over the anatomy\\n"
        "(a glass brain), instead of compositing it sample by sample.");
  if (changed) controller_.noteChange();
}

void ViewerApp::drawActivitySection() {
  if (!ImGui::CollapsingHeader("Activity (applied by reloading)")) return;
  engine::LoadOptions& p = pendingLoad_;
  ActivitySpec& a = p.activity;
  const FunctionalSeries& f = *controller_.session->data().functional;
  if (controller_.session->data().statisticalMap) {
    ImGui::TextWrapped("This functional file is 3D: a statistical map, shown as it is.");
    return;
  }
  int kind = !p.blocks.empty() || !p.eventsPath.empty() ? 1
             : a.baseline == BaselineKind::Rolling      ? 2
                                                        : 0;
  const char* kinds[] = {"first volumes", "rest blocks", "rolling window"};
  if (ImGui::Combo("baseline", &kind, kinds, 3)) {
    a.baseline = kind == 2 ? BaselineKind::Rolling : BaselineKind::FirstVolumes;
    if (kind != 1) p.blocks.clear(), p.eventsPath.clear();
    if (kind == 1 && p.blocks.empty() && p.eventsPath.empty()) p.blocks = {30, 30, 0};
  }
  if (kind == 0) {
    ImGui::InputInt("volumes##baseline", &p.baselineVolumes);
    p.baselineVolumes = std::clamp(p.baselineVolumes, 1, static_cast<int>(f.timePoints()));
  } else if (kind == 1) {
    if (!p.blocks.empty()) {
      p.blocks.resize(3, 0.0);
      float b[3] = {float(p.blocks[0]), float(p.blocks[1]), float(p.blocks[2])};
      if (ImGui::InputFloat3("rest, task, offset s", b))
        p.blocks = {std::max(b[0], 0.1f), std::max(b[1], 0.1f), std::max(b[2], 0.0f)};
    }
    if (ImGui::InputText("events.tsv", eventsPath_, sizeof eventsPath_)) {
      p.eventsPath = eventsPath_;
      if (!p.eventsPath.empty())
        p.blocks.clear();
      else if (p.blocks.empty())
        p.blocks = {30, 30, 0};
    }
    float lag = static_cast<float>(p.hrfLagSeconds);
    if (ImGui::SliderFloat("HRF lag s", &lag, 0, 15, "%.1f")) p.hrfLagSeconds = lag;
  } else {
    ImGui::InputInt("window volumes", &a.rollingWindow);
    a.rollingWindow = std::clamp(a.rollingWindow, 1, static_cast<int>(f.timePoints()));
  }
  int measure = static_cast<int>(a.measure);
  const char* measures[] = {"difference", "percent signal change", "z-score"};
  if (ImGui::Combo("measure", &measure, measures, 3))
    a.measure = static_cast<ActivityMeasure>(measure);
  int smoothing = static_cast<int>(a.smoothing);
  const char* smoothings[] = {"none", "moving average", "gaussian (FWHM)"};
  if (ImGui::Combo("smooth in time", &smoothing, smoothings, 3))
    a.smoothing = static_cast<TemporalSmoothing>(smoothing);
  if (a.smoothing != TemporalSmoothing::None) {
    float width = static_cast<float>(a.smoothingWidth);
    if (ImGui::SliderFloat("width (volumes)", &width, 1, 15, "%.1f")) a.smoothingWidth = width;
  }
  ImGui::InputInt("min cluster voxels", &p.clusters.minVoxels);
  p.clusters.minVoxels = std::max(0, p.clusters.minVoxels);
  if (p.clusters.minVoxels > 1) {
    int c = p.clusters.connectivity == 6 ? 0 : p.clusters.connectivity == 18 ? 1 : 2;
    const char* connectivities[] = {"6 (faces)", "18 (edges)", "26 (corners)"};
    if (ImGui::Combo("connectivity", &c, connectivities, 3))
      p.clusters.connectivity = c == 0 ? 6 : c == 1 ? 18 : 26;
    ImGui::Checkbox("judge clusters on the whole run", &p.clusters.wholeRun);
  }
  if (ImGui::Button("Apply (reload)")) {
    engine::LoadOptions load = pendingLoad_;
    load.anatPath = controller_.session->load.anatPath;
    load.funcPath = controller_.session->load.funcPath;
    startLoad(load);
  }
  ImGui::SameLine();
  ImGui::TextDisabled("precomputed for every time point");
}

void ViewerApp::drawClipSection() {
  if (!ImGui::CollapsingHeader("Clip planes")) return;
  bool changed = false;
  const Grid& g = controller_.session->data().anatomy.grid;
  double radius = 0;
  for (const Vec3& c : g.cornersWorld()) radius = std::max(radius, length(c - g.centreWorld()));
  for (int i = 0; i < 3; ++i) {
    ViewClipPlane& p = controller_.settings.clipPlanes[static_cast<std::size_t>(i)];
    ImGui::PushID(i);
    char label[32];
    std::snprintf(label, sizeof label, "plane %d", i + 1);
    changed |= ImGui::Checkbox(label, &p.enabled);
    if (p.enabled) {
      ImGui::SameLine();
      // Presets: the side each removes.
      struct Preset {
        const char* name;
        double azimuth, elevation;
      };
      for (const Preset& preset : {Preset{"R", 90, 0}, Preset{"L", -90, 0}, Preset{"A", 0, 0},
                                   Preset{"P", 180, 0}, Preset{"S", 0, 90}, Preset{"I", 0, -90}}) {
        if (ImGui::SmallButton(preset.name))
          p.azimuthDeg = preset.azimuth, p.elevationDeg = preset.elevation, changed = true;
        ImGui::SameLine();
      }
      ImGui::NewLine();
      changed |= sliderDouble("normal azimuth", p.azimuthDeg, -180, 180, "%.0f deg");
      changed |= sliderDouble("normal elevation", p.elevationDeg, -90, 90, "%.0f deg");
      changed |= sliderDouble("offset mm", p.offsetMm, -radius, radius, "%.1f");
    }
    ImGui::PopID();
  }
  changed |= ImGui::Checkbox("cutaway (remove only where all planes remove)",
                             &controller_.settings.cutaway);
  if (changed) controller_.noteChange();
}

}  // namespace boldray::viewer
