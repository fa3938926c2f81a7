#pragma once
// `boldray view`: the interactive viewer (GLFW window, OpenGL 3.3 core, Dear ImGui).

#include <optional>
#include <string>

#include "boldray/engine/live_run.h"
#include "boldray/engine/options.h"
#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"

namespace boldray::viewer {

struct ViewerOptions {
  engine::LoadOptions load;  ///< empty anatomy path: the default data
  std::string defaultData;   ///< folder of the default data (made when missing)
  std::string script;        ///< actions to run, then quit (see script.h)
  std::string windowSize = "1280x800";
  std::string renderer = "auto";
  std::string atlas;        ///< a label atlas by name (aal, aicha, jhu) or file; "": none
  std::string atlasLabels;  ///< its label list (default: the one beside it)
  std::vector<engine::OverlayOptions> overlays;  ///< the layer list's first layers (--overlay)
  double showThroughMm = 0;                      ///< --show-through
  /// --scene: a scene file's picture options (its look, camera, mode, time), applied to the
  /// first study loaded.
  std::optional<frontend::PictureOptions> scenePicture;
  /// --follow DIR: a live run, its anatomy --anat or DIR/anat.nii.gz (engine/live_run.h).
  engine::FollowOptions follow;
};

/// Thrown when no window can be opened (no display): the caller may fall back to headless.
struct NoDisplayError : Error {
  using Error::Error;
};

/// Runs the viewer until its window closes (or its script quits); returns the exit status.
int runViewer(const ViewerOptions& options);

}  // namespace boldray::viewer
