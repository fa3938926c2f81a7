// The viewer's layout: the 3D view, the three slices under it and the control panel.

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "live_feed.h"
#include "panel_widgets.h"
#include "viewer_app.h"

namespace boldray::viewer {
namespace {

constexpr float kPanelWidth = 390;
constexpr ImGuiWindowFlags kFixedWindow = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                          ImGuiWindowFlags_NoSavedSettings |
                                          ImGuiWindowFlags_NoBringToFrontOnFocus;

ImTextureID textureId(const Texture& t) {
  return reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(t.id));
}

float sliceStripHeight(float windowHeight) {
  return std::clamp(windowHeight * 0.3f, 150.0f, 320.0f);
}

const char* sliceName(SliceAxis axis) {
  switch (axis) {
    case SliceAxis::Axial:
      return "axial";
    case SliceAxis::Coronal:
      return "coronal";
    case SliceAxis::Sagittal:
      return "sagittal";
  }
  return "";
}

}  // namespace

void ViewerApp::drawFrame() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  updateSlices();
  draw3DView();
  drawSlices();
  drawPanel();
  if (const auto chosen = browser_.draw()) loadFile(*chosen, browserRole_);
  (void)display;
}

void ViewerApp::draw3DView() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const ImVec2 size(std::max(64.0f, display.x - kPanelWidth),
                    std::max(64.0f, display.y - sliceStripHeight(display.y)));
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0);
  ImGui::Begin("##view", nullptr, kFixedWindow | ImGuiWindowFlags_NoScrollWithMouse);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("view", size,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  viewRect_ = {origin.x, origin.y, size.x, size.y};
  handleViewInput(viewRect_);
  if (atlas_ && controller_.session && ImGui::IsItemHovered() && !ImGui::IsAnyMouseDown()) {
    // The region of the surface under the mouse (picked as a click would), looked up again
    // only when the mouse moves.
    const ImVec2 m = ImGui::GetIO().MousePos;
    if (m.x != hoverMouse_.x || m.y != hoverMouse_.y) {
      hoverMouse_ = m;
      const auto hit = surfaceAt(viewRect_, m.x, m.y);
      hoverLabel_ = hit ? atlasLabelAt(*hit) : "";
      if (hit && hoverLabel_.empty()) hoverLabel_ = "(no region)";
    }
    if (!hoverLabel_.empty()) ImGui::SetTooltip("%s", hoverLabel_.c_str());
  }
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 end(origin.x + size.x, origin.y + size.y);
  if (gpuTexture_)  // the GPU backend's own texture: GL's rows, bottom to top
    draw->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(gpuTexture_)), origin,
                   end, ImVec2(0, 1), ImVec2(1, 0));
  else if (viewTexture_.id)
    draw->AddImage(textureId(viewTexture_), origin, end);

  if (controller_.session &&
      shown_) {  // the crosshair, projected with the camera of the shown frame
    const CameraFrame f = cameraFrame(shown_->camera, shown_->width, shown_->height);
    const Vec3 d = controller_.crosshairWorld - f.eyeWorld;
    const double depth = dot(d, f.forwardWorld);
    if (depth > 0) {
      const double nx = dot(d, f.rightWorld) / (depth * f.tanHalfFovY * f.aspect);
      const double ny = dot(d, f.upWorld) / (depth * f.tanHalfFovY);
      const ImVec2 p(origin.x + float((nx + 1) / 2) * size.x,
                     origin.y + float((1 - ny) / 2) * size.y);
      draw->AddCircle(p, 7, IM_COL32(0, 255, 120, 220), 16, 1.5f);
      draw->AddLine(ImVec2(p.x - 12, p.y), ImVec2(p.x - 4, p.y), IM_COL32(0, 255, 120, 220));
      draw->AddLine(ImVec2(p.x + 4, p.y), ImVec2(p.x + 12, p.y), IM_COL32(0, 255, 120, 220));
    }
  }
  char text[256];
  if (controller_.session) {
    const int fps = static_cast<int>(shownTimes_.size());
    if (controller_.session->hasFunctional())
      std::snprintf(text, sizeof text, "%s   t = %lld / %lld   %d fps   %.0f ms  %dx%d%s",
                    std::string(renderModeName(controller_.settings.mode)).c_str(),
                    static_cast<long long>(controller_.settings.time),
                    static_cast<long long>(controller_.session->timePoints() - 1), fps,
                    lastRenderMs_, shown_ ? shown_->width : 0, shown_ ? shown_->height : 0,
                    shown_ && !shown_->fullResolution ? " (reduced)" : "");
    else
      std::snprintf(text, sizeof text, "%s   %d fps   %.0f ms",
                    std::string(renderModeName(controller_.settings.mode)).c_str(), fps,
                    lastRenderMs_);
    draw->AddText(ImVec2(origin.x + 8, origin.y + 6), IM_COL32(230, 230, 230, 255), text);
    if (const LiveFeed* feed = controller_.session->feed.get()) {  // the live badge
      std::snprintf(text, sizeof text,
                    feed->ended() ? "run ended: %zu volumes" : "LIVE  %zu volumes",
                    feed->volumes().size());
      const ImVec2 at(origin.x + 8, origin.y + 24);
      const ImVec2 extent = ImGui::CalcTextSize(text);
      draw->AddRectFilled(
          ImVec2(at.x - 4, at.y - 2), ImVec2(at.x + extent.x + 4, at.y + extent.y + 2),
          feed->ended() ? IM_COL32(70, 70, 70, 220) : IM_COL32(200, 30, 30, 220), 3);
      draw->AddText(at, IM_COL32(255, 255, 255, 255), text);
    }
  }
  if (loading_) {
    ImGui::SetCursorScreenPos(ImVec2(origin.x + size.x * 0.25f, origin.y + size.y * 0.5f));
    std::snprintf(text, sizeof text, "loading: %s", loading_->stage().c_str());
    ImGui::ProgressBar(static_cast<float>(loading_->fraction()), ImVec2(size.x * 0.5f, 0), text);
  }
  if (!error_.empty()) {
    ImGui::SetCursorScreenPos(ImVec2(origin.x + 8, origin.y + 28));
    ImGui::PushStyleColor(ImGuiCol_ChildBg, ImVec4(0.25f, 0.05f, 0.05f, 0.9f));
    ImGui::BeginChild("error", ImVec2(size.x - 16, 3.5f * ImGui::GetTextLineHeightWithSpacing()),
                      true);
    ImGui::PushTextWrapPos(0);
    ImGui::TextColored(kErrorColour, "Error: %s", error_.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::SmallButton("Dismiss")) error_.clear();
    ImGui::EndChild();
    ImGui::PopStyleColor();
  }
  if (!controller_.session && !loading_)
    draw->AddText(ImVec2(origin.x + 20, origin.y + size.y / 2), IM_COL32(200, 200, 200, 255),
                  "No data: open an anatomy in the File section, or drop a NIfTI file here.");
  ImGui::End();
  ImGui::PopStyleVar(2);
}

void ViewerApp::updateSlices() {
  if (!controller_.session) return;
  char anatomyKey[200], overlayKey[256];
  std::snprintf(anatomyKey, sizeof anatomyKey, "%p %llu %.9g %.9g %.9g %d %.9g %.9g %d",
                static_cast<const void*>(controller_.session.get()),
                static_cast<unsigned long long>(controller_.session->version.load()),
                controller_.crosshairWorld.x, controller_.crosshairWorld.y,
                controller_.crosshairWorld.z, controller_.radiological,
                controller_.settings.window.min, controller_.settings.window.max,
                controller_.settings.anatomyColormap);
  // A highlighted cluster is a row of the current table; without one the table is made only
  // while its panel is open (not on every time point of a playback).
  if (selectedCluster_ >= 0) updateClusterTable();
  SliceHighlight highlight;
  if (clusterTable_ && selectedCluster_ >= 0)
    highlight = {clusterTable_->labels.get(), static_cast<std::int32_t>(selectedCluster_ + 1)};
  std::snprintf(overlayKey, sizeof overlayKey, "%lld %.9g %.9g %d %d %d %.9g %d %d %d %.9g %p %d",
                static_cast<long long>(controller_.settings.time), controller_.settings.threshold,
                controller_.settings.maxMagnitude, controller_.settings.functionalColormap,
                static_cast<int>(controller_.settings.mode), controller_.settings.negativeColormap,
                controller_.settings.negativeThreshold, controller_.settings.showPositive,
                controller_.settings.showNegative, controller_.settings.transparentThreshold,
                controller_.settings.transparentFloor, static_cast<const void*>(highlight.labels),
                highlight.label);
  // The layers as the slices draw them, made again when the list changes.
  std::string layersKey;
  for (const ViewLayer& layer : controller_.settings.layers)
    if (layer.visible) layersKey += engine::overlayText(layer.options) + "\n";
  const bool layersChanged = layersKey != sliceLayersKey_;
  if (layersChanged) {
    sliceOverlays_.clear();
    sliceOverlayData_.clear();
    try {
      for (const ViewLayer& layer : controller_.settings.layers) {
        if (!layer.visible) continue;
        Warnings unused;
        auto& held = sliceOverlayData_.emplace_back(std::make_unique<engine::OverlayResources>());
        sliceOverlays_.push_back(engine::makeOverlayLayer(
            layer.options, controller_.session->study->overlayData(layer.options, unused), *held));
      }
    } catch (const std::exception& e) {  // checked when added: not expected here
      sliceOverlays_.clear();
      layerError_ = e.what();
    }
    sliceLayersKey_ = layersKey;
  }
  const bool anatomyChanged = sliceAnatomyKey_ != anatomyKey;
  if (anatomyChanged || layersChanged || sliceOverlayKey_ != overlayKey) {
    for (int a = 0; a < 3; ++a) {
      if (anatomyChanged) {
        slicePlanes_[a] =
            slicePlane(controller_.session->data().anatomy.grid, static_cast<SliceAxis>(a),
                       controller_.crosshairWorld, controller_.radiological);
        sliceLayers_[a] = sliceLayers(*controller_.session, controller_.settings,
                                      controller_.colormaps(), slicePlanes_[a]);
      }
      const std::vector<std::uint8_t> rgba =
          compositeSlice(sliceLayers_[a], *controller_.session, controller_.settings,
                         controller_.colormaps(), highlight, sliceOverlays_);
      sliceTextures_[a].upload(rgba.data(), slicePlanes_[a].width, slicePlanes_[a].height, true);
    }
    sliceAnatomyKey_ = anatomyKey;
    sliceOverlayKey_ = overlayKey;
  }
  const Readout r = readoutAt(*controller_.session, controller_.crosshairWorld,
                              shownTimePoint(controller_.settings));
  const auto clustered = controller_.session->clustered();
  if (timeCourseSession_ != controller_.session.get() || timeCourseIndex_ != r.functionalIndex ||
      timeCourseClusters_ != clustered.get()) {
    timeCourseSession_ = controller_.session.get();
    timeCourseIndex_ = r.functionalIndex;
    timeCourseClusters_ = clustered.get();
    timeCourse_ =
        controller_.session->study->timeCourse(controller_.crosshairWorld, clustered.get());
  }
}

void ViewerApp::drawSlices() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const float stripHeight = sliceStripHeight(display.y);
  const float stripWidth = std::max(64.0f, display.x - kPanelWidth);
  ImGui::SetNextWindowPos(ImVec2(0, display.y - stripHeight));
  ImGui::SetNextWindowSize(ImVec2(stripWidth, stripHeight));
  ImGui::Begin("##slices", nullptr, kFixedWindow);
  if (!controller_.session) {
    ImGui::End();
    return;
  }
  // Three slices and, in the fourth cell, the readout and time course under the crosshair.
  const float cellWidth = (stripWidth - 5 * ImGui::GetStyle().ItemSpacing.x) / 4;
  const float cellHeight =
      stripHeight - 2 * ImGui::GetStyle().WindowPadding.y - ImGui::GetTextLineHeightWithSpacing();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (int a = 0; a < 3; ++a) {
    const SlicePlane& p = slicePlanes_[a];
    if (a > 0) ImGui::SameLine();
    ImGui::BeginGroup();
    const double spacing = length(p.uWorld);
    const Vec3 normal{p.uWorld.x == 0 && p.vWorld.x == 0 ? 1.0 : 0.0,
                      p.uWorld.y == 0 && p.vWorld.y == 0 ? 1.0 : 0.0,
                      p.uWorld.z == 0 && p.vWorld.z == 0 ? 1.0 : 0.0};
    ImGui::Text("%s  %c = %.1f mm", sliceName(p.axis),
                "xyz"[normal.y > 0   ? 1
                      : normal.z > 0 ? 2
                                     : 0],
                dot(controller_.crosshairWorld, normal));
    (void)spacing;
    const float scale = std::min(cellWidth / p.width, cellHeight / p.height);
    const ImVec2 size(p.width * scale, p.height * scale);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    char id[16];
    std::snprintf(id, sizeof id, "slice%d", a);
    ImGui::InvisibleButton(id, size);
    if (atlas_ && ImGui::IsItemHovered()) {  // the region under the mouse
      const ImVec2 m = ImGui::GetIO().MousePos;
      const std::string region = atlasLabelAt(
          worldAtPixel(p, (m.x - origin.x) / scale - 0.5, (m.y - origin.y) / scale - 0.5));
      ImGui::SetTooltip("%s", region.empty() ? "(no region)" : region.c_str());
    }
    if (ImGui::IsItemActive() && ImGui::IsMouseDown(0)) {  // click or drag moves the crosshair
      const ImVec2 m = ImGui::GetIO().MousePos;
      const Vec3 w =
          worldAtPixel(p, (m.x - origin.x) / scale - 0.5, (m.y - origin.y) / scale - 0.5);
      for (int k = 0; k < 3; ++k)
        if (p.uWorld[k] != 0 || p.vWorld[k] != 0) controller_.crosshairWorld[k] = w[k];
    }
    const ImVec2 end(origin.x + size.x, origin.y + size.y);
    draw->AddImage(textureId(sliceTextures_[a]), origin, end);
    const auto px = pixelOfWorld(p, controller_.crosshairWorld);
    const float cx = origin.x + float(px[0] + 0.5) * scale,
                cy = origin.y + float(px[1] + 0.5) * scale;
    const ImU32 green = IM_COL32(0, 255, 120, 160);
    draw->AddLine(ImVec2(cx, origin.y), ImVec2(cx, end.y), green);
    draw->AddLine(ImVec2(origin.x, cy), ImVec2(end.x, cy), green);
    const auto letters = edgeLetters(p);
    const ImU32 label = IM_COL32(255, 220, 80, 255);
    const float mid = ImGui::GetTextLineHeight() / 2;
    draw->AddText(ImVec2(origin.x + 3, (origin.y + end.y) / 2 - mid), label,
                  std::string(1, letters[0]).c_str());
    draw->AddText(ImVec2(end.x - 12, (origin.y + end.y) / 2 - mid), label,
                  std::string(1, letters[1]).c_str());
    draw->AddText(ImVec2((origin.x + end.x) / 2 - 4, origin.y + 2), label,
                  std::string(1, letters[2]).c_str());
    draw->AddText(ImVec2((origin.x + end.x) / 2 - 4, end.y - 2 * mid - 2), label,
                  std::string(1, letters[3]).c_str());
    ImGui::EndGroup();
  }
  ImGui::SameLine();
  ImGui::BeginGroup();
  drawCrosshairSection();
  ImGui::EndGroup();
  ImGui::End();
}

void ViewerApp::drawPanel() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - kPanelWidth, 0));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, display.y));
  ImGui::Begin("boldray", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::PushItemWidth(-130);
  ImGui::Text("3D view: %d fps, last frame %.1f ms (%s)", static_cast<int>(shownTimes_.size()),
              lastRenderMs_, std::string(worker_->rendererName()).c_str());
  ImGui::Text("window: %.0f fps", ImGui::GetIO().Framerate);
  {  // the backend: the CPU ones always, the GPU one where the window has OpenGL 4.5
    const char* names[] = {"fast", "reference", "gpu"};
    int current = 0;
    for (int i = 0; i < 3; ++i)
      if (worker_->rendererName() == names[i]) current = i;
    if (ImGui::Combo("renderer", &current, names, gpuAvailable_ ? 3 : 2)) {
      try {
        setRenderer(names[current]);
        controller_.noteChange();
      } catch (const std::exception& e) {
        error_ = e.what();
      }
    }
  }
  drawFileSection();
  if (controller_.session) {
    if (ImGui::CollapsingHeader("Mode", ImGuiTreeNodeFlags_DefaultOpen)) {
      int mode = static_cast<int>(controller_.settings.mode);
      const bool f = controller_.session->hasFunctional();
      if (ImGui::RadioButton("structural (1)", &mode, 0))
        controller_.setMode(RenderMode::Structural);
      if (!f) ImGui::BeginDisabled();
      ImGui::SameLine();
      if (ImGui::RadioButton("functional (2)", &mode, 1))
        controller_.setMode(RenderMode::Functional);
      ImGui::SameLine();
      if (ImGui::RadioButton("combined (3)", &mode, 2)) controller_.setMode(RenderMode::Combined);
      if (!f) ImGui::EndDisabled();
    }
    drawLiveSection();
    drawTimeSection();
    drawModelSection();
    drawClusterSection();  // where the activity is, right under when
    drawLayerSection();
    drawAppearanceSections();
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

void ViewerApp::drawFileSection() {
  if (!ImGui::CollapsingHeader("File", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const std::string here =
      controller_.session
          ? std::filesystem::path(controller_.session->load.anatPath).parent_path().string()
          : std::string(".");
  if (ImGui::Button("Open anatomy...")) {
    browserRole_ = 1;
    browser_.open("Open anatomy", here.empty() ? "." : here);
  }
  ImGui::SameLine();
  if (ImGui::Button("Open functional...")) {
    browserRole_ = 2;
    browser_.open("Open functional run", here.empty() ? "." : here);
  }
  if (controller_.session) {
    ImGui::TextWrapped("anatomy: %s", controller_.session->load.anatPath.c_str());
    if (controller_.session->hasFunctional())
      ImGui::TextWrapped("functional: %s (%lld time points, TR %.2f s)",
                         controller_.session->load.funcPath.c_str(),
                         static_cast<long long>(controller_.session->timePoints()),
                         controller_.session->data().functional->repetitionTimeSeconds());
  }
  ImGui::TextDisabled("or drop NIfTI files on the window");
  if (loading_) {
    ImGui::ProgressBar(static_cast<float>(loading_->fraction()), ImVec2(-1, 0),
                       loading_->stage().c_str());
  }
  if (!controller_.status.empty()) ImGui::TextWrapped("%s", controller_.status.c_str());
  if (!error_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kErrorColour);
    ImGui::TextWrapped("Error: %s", error_.c_str());
    ImGui::PopStyleColor();
  }
  if (!warnings_.empty() && ImGui::TreeNode("warnings", "%zu warnings", warnings_.size())) {
    ImGui::PushStyleColor(ImGuiCol_Text, kWarningColour);
    for (const std::string& w : warnings_) ImGui::TextWrapped("%s", w.c_str());
    ImGui::PopStyleColor();
    ImGui::TreePop();
  }
}

void ViewerApp::drawLiveSection() {
  const LiveFeed* feed = controller_.session->feed.get();
  if (!feed || !ImGui::CollapsingHeader("Live run", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const std::vector<engine::LiveVolume>& volumes = feed->volumes();
  std::size_t flagged = 0, censored = 0;
  for (const engine::LiveVolume& v : volumes) flagged += v.flagged, censored += v.censored;
  if (feed->ended())
    ImGui::Text("the run has ended: %zu volumes (%zu flagged, %zu censored)", volumes.size(),
                flagged, censored);
  else
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "LIVE: %zu volumes (%zu flagged, %zu censored)",
                       volumes.size(), flagged, censored);
  ImGui::TextDisabled("following %s", feed->follow().dir.c_str());
  if (ImGui::Checkbox("show the newest volume", &controller_.followLive) && controller_.followLive)
    controller_.liveGrew();
  if (volumes.empty()) return;
  const engine::LiveVolume& last = volumes.back();
  const double took = last.readMs + last.realignMs + last.modelMs;
  ImGui::Text("last: FD %.2f mm, read %.0f + realign %.0f + model %.0f = %.0f ms",
              last.framewiseDisplacementMm, last.readMs, last.realignMs, last.modelMs, took);
  // The motion: framewise displacement (the limit dashed) and the translations (x red, y green,
  // z blue), one point a volume.
  const float width = ImGui::GetContentRegionAvail().x, height = 60;
  for (int plot = 0; plot < 2; ++plot) {
    ImGui::TextDisabled(
        plot == 0 ? "framewise displacement (mm; limit %.2f)" : "translation x, y, z (mm)",
        feed->follow().fdLimitMm);
    const ImVec2 at = ImGui::GetCursorScreenPos();
    ImGui::Dummy(ImVec2(width, height));
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(at, ImVec2(at.x + width, at.y + height), IM_COL32(25, 25, 28, 255));
    double lo = 0, hi = plot == 0 ? 2 * feed->follow().fdLimitMm : 0.5;
    for (const engine::LiveVolume& v : volumes)
      for (int a = 0; a < (plot == 0 ? 1 : 3); ++a) {
        const double value = plot == 0 ? v.framewiseDisplacementMm : v.motion.translationMm[a];
        lo = std::min(lo, value);
        hi = std::max(hi, value);
      }
    const auto point = [&](std::size_t i, double value) {
      const double x = volumes.size() > 1 ? double(i) / double(volumes.size() - 1) : 0;
      return ImVec2(at.x + float(x) * width,
                    at.y + height - float((value - lo) / (hi - lo)) * height);
    };
    if (plot == 0) {
      const ImVec2 a = point(0, feed->follow().fdLimitMm),
                   b = point(volumes.size() - 1, feed->follow().fdLimitMm);
      draw->AddLine(ImVec2(at.x, a.y), ImVec2(at.x + width, b.y), IM_COL32(200, 80, 80, 160));
    }
    const ImU32 colours[] = {IM_COL32(230, 90, 80, 255), IM_COL32(90, 200, 90, 255),
                             IM_COL32(90, 140, 240, 255)};
    for (int a = 0; a < (plot == 0 ? 1 : 3); ++a)
      for (std::size_t i = 1; i < volumes.size(); ++i) {
        const auto value = [&](std::size_t k) {
          return plot == 0 ? volumes[k].framewiseDisplacementMm
                           : volumes[k].motion.translationMm[a];
        };
        draw->AddLine(point(i - 1, value(i - 1)), point(i, value(i)),
                      plot == 0 ? IM_COL32(230, 230, 230, 255) : colours[a]);
      }
  }
}

void ViewerApp::drawTimeSection() {
  if (!controller_.session->hasFunctional() ||
      !ImGui::CollapsingHeader("Time", ImGuiTreeNodeFlags_DefaultOpen))
    return;
  const FunctionalSeries& f = *controller_.session->data().functional;
  if (const auto model = controller_.session->study->sharedModel()) {
    // The model's map, or the run at a time point cleaned of its drift and confounds.
    if (ImGui::Checkbox("the model's map", &controller_.settings.modelMap))
      controller_.noteChange();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "%s\nOff (or a time point chosen): the run at that time point, as %% "
          "signal change\nafter the model's drift, confounds and constant, at the "
          "voxels it shows.",
          model->summary().c_str());
  }
  int t = static_cast<int>(controller_.settings.time);
  if (ImGui::SliderInt("time point", &t, 0, static_cast<int>(f.timePoints() - 1))) {
    controller_.setTime(t);
    controller_.followLive = false;  // held by the user (the Live section follows again)
  }
  ImGui::Text("t = %.1f s  (TR %.2f s)", f.timeOfSeconds(controller_.settings.time),
              f.repetitionTimeSeconds());
  if (ImGui::Button("|<")) controller_.setTime(0);
  ImGui::SameLine();
  if (ImGui::Button("<")) controller_.setTime(controller_.settings.time - 1);
  ImGui::SameLine();
  if (ImGui::Button(controller_.playback.playing ? "Pause (space)" : "Play (space)")) {
    controller_.playback.playing = !controller_.playback.playing;
    controller_.playback.lastStep = Clock::now();
  }
  ImGui::SameLine();
  if (ImGui::Button(">")) controller_.setTime(controller_.settings.time + 1);
  ImGui::SameLine();
  if (ImGui::Button(">|")) controller_.setTime(f.timePoints() - 1);
  ImGui::SameLine();
  ImGui::Checkbox("loop", &controller_.playback.loop);
  ImGui::Combo("speed", &controller_.playback.speedIndex, kSpeedNames, IM_ARRAYSIZE(kSpeedNames));
  if (ImGui::Checkbox("interpolate between time points", &controller_.playback.interpolate) &&
      !controller_.playback.interpolate) {
    controller_.settings.timeFraction = 0;
    controller_.noteChange();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Smooth playback: frames between two time points show the activity\n"
        "interpolated linearly between them.");
  ImGui::InputInt("baseline volumes", &baselineVolumes_);
  baselineVolumes_ = std::clamp(baselineVolumes_, 1, static_cast<int>(f.timePoints()));
  if (baselineVolumes_ != controller_.session->load.baselineVolumes) {
    ImGui::SameLine();
    if (ImGui::Button("Apply")) {
      engine::LoadOptions load = controller_.session->load;
      load.baselineVolumes = baselineVolumes_;
      startLoad(load);
    }
  }
  ImGui::TextDisabled("baseline = mean of the first %d volume(s)",
                      controller_.session->load.baselineVolumes);
}

void ViewerApp::drawAppearanceSections() {
  if (ImGui::CollapsingHeader("Anatomy", ImGuiTreeNodeFlags_DefaultOpen)) {
    const Histogram& h = controller_.session->histogram;
    const ImVec2 plotStart = ImGui::GetCursorScreenPos();
    ImGui::PlotHistogram("##histogram", h.counts.data(), static_cast<int>(h.counts.size()), 0,
                         nullptr, 0, FLT_MAX, ImVec2(ImGui::CalcItemWidth(), 60));
    const ImVec2 plotSize = ImGui::GetItemRectSize();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    for (double edge : {controller_.settings.window.min, controller_.settings.window.max}) {
      const float x = plotStart.x + float((edge - h.min) / (h.max - h.min)) * plotSize.x;
      if (x >= plotStart.x && x <= plotStart.x + plotSize.x)
        draw->AddLine(ImVec2(x, plotStart.y), ImVec2(x, plotStart.y + plotSize.y),
                      IM_COL32(80, 200, 255, 255), 2);
    }
    ImGui::SameLine();
    ImGui::TextDisabled("histogram\n(log count)");
    float lo = static_cast<float>(controller_.settings.window.min),
          hi = static_cast<float>(controller_.settings.window.max);
    const float speed = static_cast<float>((h.max - h.min) / 500);
    if (ImGui::DragFloatRange2("window", &lo, &hi, speed, static_cast<float>(h.min),
                               static_cast<float>(h.max), "min %.4g", "max %.4g") &&
        hi > lo) {
      controller_.settings.window = {lo, hi};
      controller_.noteChange();
    }
    if (sliderDouble("opacity##anatomy", controller_.settings.anatomyOpacity, 0.001, 1, "%.3f",
                     ImGuiSliderFlags_Logarithmic))
      controller_.noteChange();
    if (colormapCombo("colour map##anatomy", controller_.settings.anatomyColormap,
                      controller_.colormaps()))
      controller_.noteChange();
    if (ImGui::Checkbox("gradient shading", &controller_.settings.shading))
      controller_.noteChange();
  }
  if (controller_.session->hasFunctional()) {
    drawActivationSection();
    drawActivitySection();
  }
  drawClipSection();
  if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (sliderDouble("step (voxels)", controller_.settings.stepVoxels, 0.25, 4, "%.2f"))
      controller_.noteChange();
    if (ImGui::Checkbox("opacity correction", &controller_.settings.opacityCorrection))
      controller_.noteChange();
    ImGui::SliderInt("fps while moving", &targetFps_, 5, 60);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "While you drag or play, frames are reduced to keep this rate;\n"
          "they refine to full size when you stop.");
    ImGui::Checkbox("radiological slices (L on the right)", &controller_.radiological);
  }
  if (ImGui::CollapsingHeader("Camera and screenshot", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("azimuth %.1f, elevation %.1f, zoom %.2f", controller_.camera.azimuthDeg,
                controller_.camera.elevationDeg, controller_.camera.zoom);
    ImGui::TextDisabled(
        "left-drag rotate, right/middle-drag pan, wheel zoom,\n"
        "click pick, double-click reset (R)");
    if (ImGui::Button("Reset camera")) controller_.resetCamera();
    ImGui::SameLine();
    if (ImGui::Button("Copy camera as CLI arguments")) {
      copiedCommand_ = commandLine();
      glfwSetClipboardString(window_, copiedCommand_.c_str());
      controller_.status = "copied the render command to the clipboard";
    }
    if (!copiedCommand_.empty()) {
      ImGui::PushTextWrapPos(0);
      ImGui::TextDisabled("%s", copiedCommand_.c_str());
      ImGui::PopTextWrapPos();
    }
    ImGui::InputText("##shot", screenshotPath_, sizeof screenshotPath_);
    ImGui::SameLine();
    if (ImGui::Button("Save screenshot")) saveView(screenshotPath_);
    // A figure for a paper: this view (or a layout of views) with colour bars, orientation
    // labels and a scale bar, as `boldray figure` draws it.
    const char* layouts[] = {"this view", "lateral-medial", "left-right", "four"};
    ImGui::InputText("##figure", figurePath_, sizeof figurePath_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(120);
    ImGui::Combo("##layout", &figureLayout_, layouts, 4);
    ImGui::SameLine();
    if (ImGui::Button("Save figure"))
      saveFigure(figurePath_, figureLayout_ ? layouts[figureLayout_] : "");
    ImGui::InputText("##scene", scenePath_, sizeof scenePath_);
    ImGui::SameLine();
    if (ImGui::Button("Save scene")) {
      try {
        controller_.saveScene(scenePath_);
      } catch (const std::exception& e) {
        error_ = e.what();
      }
    }
    drawMovieControls();
  }
}

void ViewerApp::drawMovieControls() {
  const char* kinds[] = {"turntable", "time series"};
  ImGui::Combo("movie", &movieKind_, kinds, controller_.session->hasFunctional() ? 2 : 1);
  if (movieKind_ == 0)
    ImGui::SliderInt("frames in a turn", &movieFrames_, 2, 720);
  else
    ImGui::SliderInt("frames per volume", &movieFramesPerVolume_, 1, 10);
  ImGui::SliderFloat("movie fps", &movieFps_, 1, 60, "%.0f");
  ImGui::InputText("##movie", moviePath_, sizeof moviePath_);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("NAME.mp4 (H.264), NAME.gif, or a folder for PNG frames");
  ImGui::SameLine();
  const bool running = movieJob_ && !movieJob_->finished;
  if (!running && ImGui::Button("Export movie")) startMovie();
  if (running) {
    if (ImGui::Button("Cancel")) movieJob_->cancel = true;
    const int total = std::max(1, movieJob_->total.load());
    char text[64];
    std::snprintf(text, sizeof text, "%d / %d frames", movieJob_->done.load(), total);
    ImGui::ProgressBar(float(movieJob_->done.load()) / total, ImVec2(-1, 0), text);
  } else if (movieJob_) {
    if (movieJob_->error.empty())
      ImGui::TextWrapped("wrote %s", movieJob_->path.c_str());
    else
      ImGui::TextColored(kErrorColour, "%s", movieJob_->error.c_str());
  }
}

void ViewerApp::drawCrosshairSection() {
  const Readout r = readoutAt(*controller_.session, controller_.crosshairWorld,
                              shownTimePoint(controller_.settings));
  ImGui::Text("crosshair %.1f, %.1f, %.1f mm", r.world.x, r.world.y, r.world.z);
  if (atlas_) {
    const std::string region = atlasLabelAt(r.world);
    ImGui::Text("%s: %s", atlasName_.c_str(), region.empty() ? "(no region)" : region.c_str());
  }
  if (r.anatomyInside)
    ImGui::Text("anat [%lld %lld %lld] %.4g", static_cast<long long>(r.anatomyVoxel[0]),
                static_cast<long long>(r.anatomyVoxel[1]),
                static_cast<long long>(r.anatomyVoxel[2]), r.anatomyValue);
  else
    ImGui::TextDisabled("outside the anatomy");
  // Every shown layer's value (or label) under the crosshair.
  for (std::size_t k = 0; k < controller_.settings.layers.size(); ++k) {
    const ViewLayer& layer = controller_.settings.layers[k];
    if (!layer.visible) continue;
    const std::string value = controller_.session->study->overlayReadout(layer.options, r.world);
    ImGui::Text("layer %zu %s: %s", k + 1,
                std::filesystem::path(layer.options.path).filename().string().c_str(),
                value.empty() ? "-" : value.c_str());
  }
  if (controller_.session->hasFunctional()) {
    if (r.functionalInside) {
      ImGui::Text("func [%lld %lld %lld] %.4g", static_cast<long long>(r.functionalVoxel[0]),
                  static_cast<long long>(r.functionalVoxel[1]),
                  static_cast<long long>(r.functionalVoxel[2]), r.functionalValue);
      if (std::isfinite(r.z)) {
        ImGui::SameLine();
        ImGui::Text("  model z %.2f", r.z);
      }
      ImGui::Text(
          "activity %+.4g%s", r.activity,
          std::abs(r.activity) >= controller_.settings.threshold ? " (above threshold)" : "");
      drawTimeCourse();
    } else {
      ImGui::TextDisabled("outside the functional volume");
    }
  }
}

void ViewerApp::drawTimeCourse() {
  if (timeCourse_.values.empty()) return;
  const float width = (ImGui::GetIO().DisplaySize.x - kPanelWidth) / 4 - 12;
  const ImVec2 size(
      std::max(60.0f, width),
      std::max(40.0f, ImGui::GetContentRegionAvail().y - ImGui::GetTextLineHeightWithSpacing()));
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("timecourse", size);
  const bool plotHovered = ImGui::IsItemHovered();
  const auto n = static_cast<int>(timeCourse_.values.size());
  if (ImGui::IsItemActive() && n > 1) {  // click or drag in the plot picks the time point
    const float fx = (ImGui::GetIO().MousePos.x - origin.x) / size.x;
    controller_.setTime(std::lround(std::clamp(fx, 0.0f, 1.0f) * (n - 1)));
  }
  const double base = timeCourse_.baseline;
  const double below = controller_.settings.negativeColormap >= 0
                           ? controller_.settings.negativeThreshold
                           : controller_.settings.threshold;
  double lo = base - below, hi = base + controller_.settings.threshold;
  for (float v : timeCourse_.values) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  for (float v : timeCourse_.fitted) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  if (!(hi > lo)) hi = lo + 1;
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto toScreen = [&](double i, double v) {
    return ImVec2(origin.x + float(n > 1 ? i / (n - 1) : 0.5) * size.x,
                  origin.y + float((hi - v) / (hi - lo)) * size.y);
  };
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                      IM_COL32(20, 20, 24, 255));
  // A model's events shaded, as FSL's FEAT report shades them under its fit.
  const std::shared_ptr<const engine::ModelPicture> model =
      controller_.session->study->sharedModel();
  const double tr = controller_.session->data().functional->repetitionTimeSeconds();
  if (model && tr > 0)
    for (const model::Event& e : model->result->events)
      draw->AddRectFilled(
          toScreen(std::clamp(e.onsetSeconds / tr, 0.0, double(n - 1)), hi),
          toScreen(std::clamp((e.onsetSeconds + e.durationSeconds) / tr, 0.0, double(n - 1)), lo),
          IM_COL32(60, 90, 60, 110));
  // The band |activity| < threshold around the baseline: inside it nothing is drawn.
  draw->AddRectFilled(toScreen(0, base + controller_.settings.threshold),
                      toScreen(n - 1, base - below), IM_COL32(70, 70, 90, 120));
  draw->AddLine(toScreen(0, base), toScreen(n - 1, base), IM_COL32(150, 150, 170, 200));
  for (int i = 1; i < n; ++i)
    draw->AddLine(toScreen(i - 1, timeCourse_.values[i - 1]), toScreen(i, timeCourse_.values[i]),
                  IM_COL32(255, 200, 60, 255), 1.5f);
  for (int i = 1; i < int(timeCourse_.fitted.size()); ++i)  // the model's fit over the data
    draw->AddLine(toScreen(i - 1, timeCourse_.fitted[std::size_t(i - 1)]),
                  toScreen(i, timeCourse_.fitted[std::size_t(i)]), IM_COL32(90, 200, 255, 255),
                  2.0f);
  const ImVec2 top = toScreen(double(controller_.settings.time), hi),
               bottom = toScreen(double(controller_.settings.time), lo);
  draw->AddLine(top, bottom, IM_COL32(255, 80, 80, 255), 2);
  ImGui::TextDisabled(model                    ? "data and model fit, %% signal change (hover)"
                      : timeCourse_.isActivity ? "activity (hover for the key)"
                                               : "signal (hover for the key)");
  if ((ImGui::IsItemHovered() || plotHovered) && model)
    ImGui::SetTooltip(
        "The voxel under the crosshair: yellow = the run cleaned of the model's\n"
        "drift, confounds and constant, blue = the model's fit, green = the events,\n"
        "red line = the time point shown. Click to go to a time point.");
  else if (ImGui::IsItemHovered() || plotHovered)
    ImGui::SetTooltip(
        "Time course of the functional voxel under the crosshair:\n"
        "gray line = baseline, band = baseline +- threshold,\n"
        "red line = the time point shown. Click to go to a time point.");
}

}  // namespace boldray::viewer
