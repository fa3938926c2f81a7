// `boldray view`: the interactive viewer (apps/viewer) on the command line.

#include <cstdio>
#include <set>

#include "boldray/engine/backends.h"
#include "boldray/engine/overlays.h"
#include "boldray/frontend/command_line.h"
#include "commands.h"
#include "script.h"
#include "viewer.h"

namespace boldray::cli {

void addViewCommand(CLI::App& app) {
  auto o = std::make_shared<viewer::ViewerOptions>();
  o->defaultData = "out";
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Interactive viewer: rotate, scrub and play the run (no files: the default data). Keys: "
      "space play/pause, left/right time point, 1/2/3 or M mode, R reset camera, L loop");
  frontend::addLoadOptions(*cmd, o->load, false);
  cmd->add_option("--data", o->defaultData,
                  "Folder of the default data (DATA/data/dataset1, made when missing)");
  cmd->add_option(
         "--script", o->script,
         "Run the viewer actions in FILE, one a line, then quit (--script-verbs lists them)")
      ->check(CLI::ExistingFile);
  cmd->add_flag_callback(
      "--script-verbs",
      [] {
        for (const viewer::ScriptVerb& v : viewer::scriptVerbs()) std::printf("%s\n", v.usage);
        throw CLI::Success();
      },
      "List the actions a --script file may use, and exit");
  cmd->add_option("--window-size", o->windowSize, "Window size WIDTHxHEIGHT");
  cmd->add_option(
      "--renderer", o->renderer,
      "Backend: auto (default: gpu where there is a GPU, else fast), fast, reference or gpu");
  cmd->add_option("--atlas", o->atlas,
                  "Label atlas for the cluster table and readouts: aal, aicha, jhu (mricron-data) "
                  "or a label image");
  cmd->add_option("--atlas-labels", o->atlasLabels,
                  "The atlas's label list (default: the .txt beside the image)");
  cmd->add_option_function<std::vector<std::string>>(
      "--overlay",
      [o](const std::vector<std::string>& texts) {
        for (const std::string& text : texts) o->overlays.push_back(engine::parseOverlay(text));
      },
      "An overlay layer FILE[:key=value,...] as render takes it (repeatable; the layer list "
      "edits them)");
  auto scene = std::make_shared<std::string>();
  cmd->add_option("--scene", *scene,
                  "Open with a scene file's options (--save-scene, the viewer's Save scene): its "
                  "look, camera, mode, time and layers; the command line's own win")
      ->check(CLI::ExistingFile);
  cmd->add_option("--show-through", o->showThroughMm,
                  "Activation seen through an opaque anatomy, DEPTH_MM (render's option)")
      ->transform([](const std::string& text) { return text == "off" ? std::string("0") : text; })
      ->check(CLI::Range(0.0, 1000.0));
  frontend::addFollowOptions(*cmd, o->follow);
  cmd->callback([o, scene] {
    if (!scene->empty()) {  // its load options, layers and show-through came as words already
      const std::vector<std::string> names = frontend::pictureOptionNames();
      const std::set<std::string> picture(names.begin(), names.end());
      o->scenePicture =
          frontend::parsePictureWords(frontend::sceneWords(*scene, [&](const std::string& n) {
            return picture.count(n) && n != "overlay" && n != "show-through";
          }));
    }
    engine::checkRendererName(o->renderer);
    if (!o->load.funcPath.empty() && !o->follow.dir.empty())
      throw Error("--follow takes the run from its folder: give no --func");
    if (!o->load.funcPath.empty() && o->load.anatPath.empty())
      throw Error("--func needs --anat (the functional run is shown over an anatomy)");
    if (!o->follow.dir.empty()) o->load = engine::withFollowedAnatomy(o->load, o->follow);
    int status = 0;
    try {
      status = viewer::runViewer(*o);
    } catch (const viewer::NoDisplayError& e) {
      std::fprintf(stderr, "boldray view: %s\n", e.what());
      throw CLI::RuntimeError(3);  // scripts/main.sh falls back to the headless job on 3
    }
    if (status != 0) throw CLI::RuntimeError(status);
  });
}

}  // namespace boldray::cli
