// `boldray figure`: several views of one study and scene in one picture (both hemispheres'
// lateral and medial faces, left and right, four sides, or a row of views), drawn at one scale,
// with the furniture shared: one colour bar per layer for the whole figure, orientation labels
// per view, a scale bar in the first.

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "boldray/engine/session.h"
#include "boldray/figure/figure_canvas.h"
#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "boldray/util/parse.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using namespace engine;

struct FigureCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  frontend::CliViewOptions view;
  frontend::ShotOptions shot;
  frontend::FurnitureOptions furniture;
  frontend::SceneOptions scene;
  std::string layout = "lateral-medial";
  std::string title;
  std::string output;
};

/// One view of the figure: where it looks from and what it cuts away.
struct PanelView {
  double azimuthDeg = 0, elevationDeg = 0;
  std::vector<ClipPlaneSpec> clips;
};

struct FigureLayout {
  int columns = 1;
  std::vector<PanelView> panels;
};

/// The views `text` names. The medial views cut the other hemisphere away at the midline
/// `midlineX` (world mm) and look at the cut from the other side.
FigureLayout parseLayout(const std::string& text, double midlineX) {
  const PanelView leftLateral{270, 0, {}}, rightLateral{90, 0, {}};
  const PanelView leftMedial{90, 0, {{Vec3{1, 0, 0}, midlineX}}};
  const PanelView rightMedial{270, 0, {{Vec3{-1, 0, 0}, -midlineX}}};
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
      layout.panels.push_back({*azimuth, *elevation, {}});
    }
    if (layout.panels.empty() || layout.panels.size() > 12)
      throw Error("--layout row: needs 1 to 12 views AZ,EL separated by ';'");
    layout.columns = static_cast<int>(layout.panels.size());
    return layout;
  }
  throw Error("--layout: '" + text +
              "' is not lateral-medial, left-right, four or row:AZ,EL;AZ,EL;...");
}

void runFigure(const FigureCommandOptions& o) {
  pictureMode(hasFunctionalInput(o.load), o.shot.mode);
  const ViewOptions base = o.view.resolve();
  checkRendererName(base.renderer);
  if (!o.scene.saveScene.empty()) {
    std::vector<std::pair<std::string, std::string>> own;
    if (o.layout != FigureCommandOptions{}.layout) own.emplace_back("layout", o.layout);
    if (!o.title.empty()) own.emplace_back("title", o.title);
    frontend::writeScene(o.scene.saveScene, o.load, {o.appearance, o.view, o.shot}, o.furniture,
                         own);
  }
  const auto study = loadStudy(o.load);
  printWarnings(study->warnings());
  const FigureLayout layout = parseLayout(o.layout, study->framedSphereWorld().centreWorld.x);
  for (const PanelView& panel : layout.panels)
    if (base.clipPlanes.size() + panel.clips.size() > 3)
      throw Error("--layout " + o.layout + ": its medial views cut at the midline, which leaves " +
                  std::to_string(3 - panel.clips.size()) + " of the 3 clip planes for --clip");
  RenderSession session(*study);
  const int rows = (static_cast<int>(layout.panels.size()) + layout.columns - 1) / layout.columns;
  const double scale = std::max(0.5, std::min(base.width, base.height) / 512.0);
  // Room for the colour bars at the right and the title at the top.
  const int margin = o.furniture.colorbar ? static_cast<int>(std::lround(140 * scale)) : 0;
  const int band = o.title.empty() ? 0 : static_cast<int>(std::lround(40 * scale));
  figure::FigureCanvas canvas(layout.columns * base.width + margin, rows * base.height + band,
                              base.background);
  printRendererNotice(base.renderer);
  figure::Furniture shared;
  for (std::size_t i = 0; i < layout.panels.size(); ++i) {
    ViewOptions view = base;
    view.azimuthDeg += layout.panels[i].azimuthDeg;
    view.elevationDeg = std::clamp(view.elevationDeg + layout.panels[i].elevationDeg, -89.9, 89.9);
    for (const ClipPlaneSpec& clip : layout.panels[i].clips) view.clipPlanes.push_back(clip);
    session.set(o.appearance, view, o.shot.mode, o.shot.time);
    if (i == 0) printWarnings(session.resources().warnings);
    Frame frame;
    session.render(frame);
    // Each view its own directions; the scale bar once (every view is at the same scale).
    figure::Furniture own = pictureFurniture(session, o.furniture, o.appearance);
    if (i == 0) shared = own;
    own.colourBars.clear();
    if (i > 0) own.scaleBarMm = 0;
    const View& v = session.view();
    canvas.placeView(toRgb8(frame), static_cast<int>(i % layout.columns) * base.width,
                     band + static_cast<int>(i / layout.columns) * base.height, own, v.camera,
                     cameraFrame(v.camera, v.width, v.height));
  }
  shared.orientationLabels = false;
  shared.scaleBarMm = 0;
  shared.title = o.title;
  shared.scale = scale;
  const View& v = session.view();
  canvas.drawOver(shared, v.camera, cameraFrame(v.camera, v.width, v.height));
  canvas.write(o.output, o.furniture.dpi);
  std::fprintf(stderr, "%s: %zu views (%s), %dx%d\n", o.output.c_str(), layout.panels.size(),
               o.layout.c_str(), canvas.width(), canvas.height());
}

}  // namespace

void addFigureCommand(CLI::App& app) {
  auto o = std::make_shared<FigureCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "figure",
      "Several views of one study in one PNG, at one scale, with a colour bar per layer, "
      "orientation labels and a scale bar (a figure for a paper)");
  frontend::addLoadOptions(*cmd, o->load, true);
  frontend::addShotOptions(*cmd, o->shot);
  frontend::addAppearanceOptions(*cmd, o->appearance);
  frontend::addViewOptions(*cmd, o->view);
  frontend::addFurnitureOptions(*cmd, o->furniture);
  frontend::addSceneOptions(*cmd, o->scene);
  cmd->add_option("--layout", o->layout,
                  "lateral-medial (both hemispheres' lateral and medial faces, the medial ones cut "
                  "at the midline), left-right, four (left, right, front, top), or "
                  "row:AZ,EL;AZ,EL;... (degrees, as --azimuth and --elevation, added to them); "
                  "--size is each view's")
      ->capture_default_str();
  cmd->add_option("--title", o->title, "A title above the views");
  cmd->add_option("-o,--output", o->output,
                  "Output file: PNG, or .svg or .pdf (the views embedded at their pixels, the "
                  "furniture as vectors and text)")
      ->required();
  cmd->callback([o] { runFigure(*o); });
}

}  // namespace boldray::cli
