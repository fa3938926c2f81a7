#pragma once
// A study's figure: its picture with furniture (render), or several views of it at one scale
// in one page (figure) — for the CLI, the viewer's "save figure" and Python alike. Views are
// drawn by a render session of the study, so each is the picture `render` draws from there.

#include <optional>
#include <string>
#include <vector>

#include "boldray/engine/session.h"
#include "boldray/figure/figure_canvas.h"

namespace boldray::figure {

/// What a figure holds besides its views (render's --colorbar, --orientation-labels,
/// --scale-bar[-mm], --dpi; figure's --layout and --title).
struct FigureRequest {
  /// lateral-medial (both hemispheres' lateral faces, and their medial faces cut at the
  /// midline), left-right, four (left, right, front, top), or row:AZ,EL;AZ,EL;... (degrees added
  /// to the view's azimuth and elevation).
  std::string layout = "lateral-medial";
  std::string title, caption;  ///< above and below the views
  bool colorbar = false, orientationLabels = false;
  double scaleBarMm = 0;  ///< 0: none; < 0: a round length
  double dpi = 0;         ///< recorded in a PNG; a pixel's size on an SVG or PDF page (0: 96)
  bool operator==(const FigureRequest&) const = default;
};

/// One view of a layout: where it looks from (added to the view's) and what it cuts away.
struct LayoutView {
  double azimuthDeg = 0, elevationDeg = 0;
  std::vector<engine::ClipPlaneSpec> clips;
};
struct FigureLayout {
  int columns = 1;
  std::vector<LayoutView> views;
};
/// The views `text` names; the medial ones cut at the midline x = `midlineX` (world mm). Throws
/// Error naming a bad layout or view.
FigureLayout parseFigureLayout(const std::string& text, double midlineX);

/// The furniture of the picture `session` last drew, as `request` asks (the colour bars'
/// titles from `appearance`'s layers and the study's units).
Furniture pictureFurniture(engine::RenderSession& session, const FigureRequest& request,
                           const engine::AppearanceOptions& appearance);

/// The picture `session` last set, with its furniture, written to `path` (PNG, SVG or PDF).
void writePicture(const std::string& path, engine::RenderSession& session,
                  const FigureRequest& request, const engine::AppearanceOptions& appearance);

struct FigureWritten {
  int width = 0, height = 0, views = 0;
};
/// The views `request.layout` names, drawn by `session` with `appearance` from `view` (each
/// view's azimuth, elevation and cuts added), in `mode` at `time`, with the colour bars once at
/// the right, the title at the top, orientation labels in each view and the scale bar in the
/// first; written to `path`. Throws Error for a bad layout or options.
FigureWritten writeFigure(const std::string& path, engine::RenderSession& session,
                          const engine::AppearanceOptions& appearance,
                          const engine::ViewOptions& view, std::optional<RenderMode> mode,
                          std::optional<double> time, const FigureRequest& request);

}  // namespace boldray::figure
