// `boldray figure`: several views of one study and scene in one picture (both hemispheres'
// lateral and medial faces, left and right, four sides, or a row of views), drawn at one scale,
// with the furniture shared: one colour bar per layer for the whole figure, orientation labels
// per view, a scale bar in the first.

#include <algorithm>
#include <cstdio>

#include "boldray/engine/session.h"
#include "boldray/figure/study_figure.h"
#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "boldray/util/parse.h"
#include "commands.h"
#include "lightbox.h"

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
  std::string title, caption;
  std::string lightbox, slices;  ///< a mosaic of slices instead of 3D views
  bool radiological = false;
  int slicePixels = 256;
  std::string output;
};

void runFigure(const FigureCommandOptions& o) {
  if (!o.scene.saveScene.empty()) {
    std::vector<std::pair<std::string, std::string>> own;
    if (o.layout != FigureCommandOptions{}.layout) own.emplace_back("layout", o.layout);
    if (!o.title.empty()) own.emplace_back("title", o.title);
    if (!o.caption.empty()) own.emplace_back("caption", o.caption);
    if (!o.lightbox.empty()) own.emplace_back("lightbox", o.lightbox);
    if (!o.slices.empty()) own.emplace_back("slices", o.slices);
    if (o.radiological) own.emplace_back("radiological", "");  // a flag
    if (o.slicePixels != FigureCommandOptions{}.slicePixels)
      own.emplace_back("slice-pixels", std::to_string(o.slicePixels));
    frontend::writeScene(o.scene.saveScene, o.load, {o.appearance, o.view, o.shot}, o.furniture,
                         own);
  }
  pictureMode(hasFunctionalInput(o.load), o.shot.mode);
  const ViewOptions base = o.view.resolve();
  checkRendererName(base.renderer);
  figure::FigureRequest request = requestOf(o.furniture, o.layout, o.title);
  request.caption = o.caption;
  if (!o.lightbox.empty() && !o.slices.empty())
    throw Error("--lightbox and --slices: give one (a mosaic along one axis, or slices by mm)");
  auto study = loadStudy(o.load);
  figure::parseFigureLayout(o.layout, 0);  // a bad layout fails before anything is drawn
  printWarnings(study->warnings());
  if (!o.lightbox.empty() || !o.slices.empty()) {
    LightboxRequest lightbox{o.appearance,   o.lightbox,    o.slices, o.shot.time,
                             o.radiological, o.slicePixels, {},       request};
    for (const OverlayOptions& overlay : o.appearance.overlays)
      lightbox.overlayTitles.push_back(layerNameOf(overlay.path));
    const LightboxWritten written = writeLightbox(o.output, std::move(study), lightbox);
    std::fprintf(stderr, "%s: %d slices, %dx%d\n", o.output.c_str(), written.slices, written.width,
                 written.height);
    return;
  }
  printRendererNotice(base.renderer);
  RenderSession session(*study);
  const figure::FigureWritten written =
      figure::writeFigure(o.output, session, o.appearance, base, o.shot.mode, o.shot.time, request);
  printWarnings(session.resources().warnings);
  std::fprintf(stderr, "%s: %d views (%s), %dx%d\n", o.output.c_str(), written.views,
               o.layout.c_str(), written.width, written.height);
}

}  // namespace

figure::FigureRequest requestOf(const frontend::FurnitureOptions& f, const std::string& layout,
                                const std::string& title) {
  figure::FigureRequest request;
  request.layout = layout;
  request.title = title;
  request.colorbar = f.colorbar;
  request.orientationLabels = f.orientationLabels;
  if (f.scaleBar || f.scaleBarMm) request.scaleBarMm = f.scaleBarMm.value_or(-1);
  request.dpi = f.dpi;
  return request;
}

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
  cmd->add_option("--caption", o->caption, "A caption below the views");
  cmd->add_option("--lightbox", o->lightbox,
                  "A mosaic of slices instead of 3D views: AXIS:N, N slices (1-100) of axial, "
                  "coronal or sagittal planes evenly over the head, drawn as the viewer's slices");
  cmd->add_option("--slices", o->slices,
                  "Slices by world position instead of 3D views: x=MM,y=MM,z=MM (a sagittal, "
                  "coronal or axial slice each, repeatable letters), in a row");
  cmd->add_flag("--radiological", o->radiological,
                "Slices with the patient's left on the right (default: neurological, left on the "
                "left); the labels say which");
  cmd->add_option("--slice-pixels", o->slicePixels, "A slice's longer side in pixels")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("-o,--output", o->output,
                  "Output file: PNG, or .svg or .pdf (the views embedded at their pixels, the "
                  "furniture as vectors and text)")
      ->required();
  cmd->callback([o] { runFigure(*o); });
}

}  // namespace boldray::cli
