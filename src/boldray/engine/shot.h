#pragma once
// One picture (or movie) of a study as `boldray render` makes it: the scene with the data's
// defaults, the time point, the view and a backend told the scene. The CLI and the Python module
// both make their pictures here, so they draw the same pixels from the same options.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "boldray/engine/movie.h"
#include "boldray/engine/options.h"
#include "boldray/engine/study.h"
#include "boldray/engine/view.h"
#include "boldray/render/renderer.h"

namespace boldray::engine {

/// The mode of a picture: `mode` when given, else combined with a run and structural without.
/// Throws Error when a mode that shows activity is asked for without a run.
RenderMode pictureMode(bool hasRun, std::optional<RenderMode> mode);

/// A prepared picture: render it with `renderer->render(view.camera, view.params, frame)`.
struct Shot {
  std::unique_ptr<SceneResources> resources;
  RenderMode mode = RenderMode::Structural;
  double time = 0;  ///< the time point shown: `time` as asked, else the most active one
  View view;
  std::unique_ptr<Renderer> renderer;  ///< told `resources->scene`
};

/// Prepares the picture `options` ask for. Throws Error for bad options (a time outside the
/// run, an unknown backend, a bad window, …).
Shot prepareShot(Study& study, const AppearanceOptions& appearance, const ViewOptions& view,
                 std::optional<RenderMode> mode, std::optional<double> time);

/// Renders `shot` into a new frame of its view's size.
Frame renderShot(Shot& shot);

/// Makes the movie `spec` asks for from `shot` (a turntable around its view, or the run from its
/// first time point to its last) into `output`; `afterFrame(done, total)` follows each frame
/// and may throw to cancel. Throws Error for a time movie without a run.
void writeShotMovie(Study& study, Shot& shot, const MovieSpec& spec, const std::string& output,
                    const std::function<void(int, int)>& afterFrame);

}  // namespace boldray::engine
