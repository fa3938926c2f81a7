#include "boldray/figure/study_figure.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "boldray/util/error.h"
#include "boldray/util/parse.h"

namespace boldray::figure {

FigureLayout parseFigureLayout(const std::string& text, double midlineX) {
  const LayoutView leftLateral{270, 0, {}}, rightLateral{90, 0, {}};
  const LayoutView leftMedial{90, 0, {{Vec3{1, 0, 0}, midlineX}}};
  const LayoutView rightMedial{270, 0, {{Vec3{-1, 0, 0}, -midlineX}}};
  if (text == "lateral-medial") return {2, {leftLateral, rightLateral, leftMedial, rightMedial}};
  if (text == "left-right") return {2, {leftLateral, rightLateral}};
  if (text == "four") return {2, {leftLateral, rightLateral, {0, 0, {}}, {0, 89.9, {}}}};
  if (text.starts_with("row:")) {
    FigureLayout layout;
    std::stringstream views(text.substr(4));
    for (std::string view; std::getline(views, view, ';');) {
      const auto comma = view.find(',');
      const auto azimuth = parseNumber(view.substr(0, comma));
      const auto elevation = comma == std::string::npos ? std::optional<double>(0)
                                                        : parseNumber(view.substr(comma + 1));
      if (!azimuth || !elevation || *elevation < -89.9 || *elevation > 89.9)
        throw Error("--layout: '" + view +
                    "' is not AZIMUTH,ELEVATION (degrees, |elevation| <= 89.9)");
      layout.views.push_back({*azimuth, *elevation, {}});
    }
    if (layout.views.empty() || layout.views.size() > 12)
      throw Error("--layout row: needs 1 to 12 views AZ,EL separated by ';'");
    layout.columns = static_cast<int>(layout.views.size());
    return layout;
  }
  throw Error("--layout: '" + text +
              "' is not lateral-medial, left-right, four or row:AZ,EL;AZ,EL;...");
}

Furniture pictureFurniture(engine::RenderSession& session, const FigureRequest& request,
                           const engine::AppearanceOptions& appearance) {
  Furniture furniture;
  if (request.colorbar) {
    std::vector<std::string> overlayTitles;
    for (const engine::OverlayOptions& overlay : appearance.overlays)
      overlayTitles.push_back(engine::layerNameOf(overlay.path));
    furniture.colourBars =
        colourBarsOf(session.resources().scene, session.mode(),
                     engine::activityTitle(session.study(), session.time()), overlayTitles);
  }
  furniture.orientationLabels = request.orientationLabels;
  furniture.scaleBarMm = request.scaleBarMm;
  furniture.background = session.view().params.background;
  return furniture;
}

void writePicture(const std::string& path, engine::RenderSession& session,
                  const FigureRequest& request, const engine::AppearanceOptions& appearance) {
  Frame frame;
  session.render(frame);
  const engine::View& view = session.view();
  FigureCanvas canvas(view.width, view.height, view.params.background);
  canvas.placeView(toRgb8(frame), 0, 0, pictureFurniture(session, request, appearance), view.camera,
                   cameraFrame(view.camera, view.width, view.height));
  canvas.write(path, request.dpi);
}

FigureWritten writeFigure(const std::string& path, engine::RenderSession& session,
                          const engine::AppearanceOptions& appearance,
                          const engine::ViewOptions& view, std::optional<RenderMode> mode,
                          std::optional<double> time, const FigureRequest& request) {
  const FigureLayout layout =
      parseFigureLayout(request.layout, session.study().framedSphereWorld().centreWorld.x);
  for (const LayoutView& v : layout.views)
    if (view.clipPlanes.size() + v.clips.size() > 3)
      throw Error("--layout " + request.layout + ": its medial views cut at the midline, which " +
                  "leaves " + std::to_string(3 - v.clips.size()) +
                  " of the 3 clip planes for --clip");
  const int rows = (static_cast<int>(layout.views.size()) + layout.columns - 1) / layout.columns;
  const double scale = std::max(0.5, std::min(view.width, view.height) / 512.0);
  // Room for the colour bars at the right and the title at the top.
  const int margin = request.colorbar ? static_cast<int>(std::lround(140 * scale)) : 0;
  const int band = request.title.empty() ? 0 : static_cast<int>(std::lround(40 * scale));
  const int foot = request.caption.empty() ? 0 : static_cast<int>(std::lround(28 * scale));
  FigureCanvas canvas(layout.columns * view.width + margin, rows * view.height + band + foot,
                      view.background);
  Furniture shared;
  for (std::size_t i = 0; i < layout.views.size(); ++i) {
    engine::ViewOptions panel = view;
    panel.azimuthDeg += layout.views[i].azimuthDeg;
    panel.elevationDeg = std::clamp(panel.elevationDeg + layout.views[i].elevationDeg, -89.9, 89.9);
    for (const engine::ClipPlaneSpec& clip : layout.views[i].clips)
      panel.clipPlanes.push_back(clip);
    session.set(appearance, panel, mode, time);
    Frame frame;
    session.render(frame);
    // Each view its own directions; the scale bar once (every view is at the same scale).
    Furniture own = pictureFurniture(session, request, appearance);
    if (i == 0) shared = own;
    own.colourBars.clear();
    if (i > 0) own.scaleBarMm = 0;
    const engine::View& drawn = session.view();
    canvas.placeView(toRgb8(frame), static_cast<int>(i % layout.columns) * view.width,
                     band + static_cast<int>(i / layout.columns) * view.height, own, drawn.camera,
                     cameraFrame(drawn.camera, drawn.width, drawn.height));
  }
  shared.orientationLabels = false;
  shared.scaleBarMm = 0;
  shared.title = request.title;
  shared.caption = request.caption;
  shared.scale = scale;
  const engine::View& last = session.view();
  canvas.drawOver(shared, last.camera, cameraFrame(last.camera, last.width, last.height));
  canvas.write(path, request.dpi);
  return {canvas.width(), canvas.height(), static_cast<int>(layout.views.size())};
}

}  // namespace boldray::figure
