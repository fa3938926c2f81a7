#pragma once
// The viewer's state that decides the 3D picture — appearance, time, camera — kept apart from
// the window code so that the camera gestures and "copy camera as CLI arguments" are plain
// functions.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "boldray/appearance/colormap.h"
#include "boldray/frontend/command_line.h"
#include "boldray/render/camera.h"
#include "boldray/render/scene.h"
#include "session.h"

namespace boldray::viewer {

/// The camera as the user moves it; the distance comes from framing the anatomy at the view's
/// aspect, exactly as `boldray render` frames it, so the CLI arguments reproduce the view.
struct CameraControl {
  double azimuthDeg = 135, elevationDeg = 25, zoom = 1;  // the demo's view
  double panRightMm = 0, panUpMm = 0;
  bool operator==(const CameraControl&) const = default;
};

/// The camera for a `width`×`height` view framing `framedSphereWorld` (the study's default
/// framing) as `boldray render` frames it.
OrbitCamera orbitCamera(const CameraControl& control, const SphereWorld& framed, int width,
                        int height);

/// Left-drag: the surface under the cursor follows it (drag right turns the front to the right).
void orbitByDrag(CameraControl& control, double dxPixels, double dyPixels);
/// Right/middle drag: the picture follows the cursor; `viewHeight` pixels span the view.
void panByDrag(CameraControl& control, const OrbitCamera& camera, int viewHeight, double dxPixels,
               double dyPixels);
/// Mouse wheel: each notch zooms by 10 %.
void zoomByWheel(CameraControl& control, double notches);

/// A clip plane as the panel sets it: a normal by azimuth and elevation (the camera's
/// convention: 0, 0 points anterior; 90, 0 right; elevation 90 superior) and its distance from
/// the anatomy's centre along the normal. It removes the side the normal points to.
struct ViewClipPlane {
  bool enabled = false;
  double azimuthDeg = 90, elevationDeg = 0, offsetMm = 0;
  bool operator==(const ViewClipPlane&) const = default;
};

/// An overlay layer as the viewer's list holds it: what `--overlay` gives, and whether it shows.
struct ViewLayer {
  engine::OverlayOptions options;
  bool visible = true;
  bool operator==(const ViewLayer&) const = default;
};

/// Appearance and time: everything of the picture but the camera.
struct ViewSettings {
  RenderMode mode = RenderMode::Combined;
  std::int64_t time = 0;
  double timeFraction = 0;  ///< temporal interpolation: shown time = time + timeFraction
  Window window;
  double anatomyOpacity = 0.08, functionalOpacity = 0.6;
  double threshold = 0, maxMagnitude = 1;
  int anatomyColormap = 0, functionalColormap = 0;  ///< indices into the viewer's map list
  int negativeColormap = -1;                        ///< −1: one map over |activity| (the paper)
  double negativeThreshold = 0;
  bool showPositive = true, showNegative = true;
  bool transparentThreshold = false;       ///< below the threshold: fade out, not hide
  double transparentFloor = 0.5;           ///< where the fade reaches 0, × the threshold
  double opacityLow = 0, opacityHigh = 1;  ///< dual coding's ramp (with an opacity map)
  bool maximumProjection = false;          ///< MIP of the activity
  bool shading = false;                    ///< gradient shading of the anatomy
  std::array<ViewClipPlane, 3> clipPlanes;
  bool cutaway = false;
  double stepVoxels = 1;
  bool opacityCorrection = true;
  /// With a model (--glm): its map instead of the time point (the cleaned run at `time`).
  bool modelMap = false;
  /// With a model: the contrast, threshold and extent shown (changed without fitting again).
  engine::ModelShown modelShown;
  /// Overlay layers over the anatomy and the run, the last on top; kept when a study is loaded.
  std::vector<ViewLayer> layers;
  double showThroughMm = 0;  ///< activation through an opaque anatomy (0: off)
  bool operator==(const ViewSettings&) const = default;
};

/// The time point the settings show to the engine: `time`, or a model's map
/// (engine::kModelMapTime).
inline std::int64_t shownTimePoint(const ViewSettings& s) {
  return s.modelMap ? std::int64_t(engine::kModelMapTime) : s.time;
}

/// Settings that show `session` as `boldray render` would by default (its window, threshold,
/// most active time point); colour maps looked up by name in `colormaps`.
ViewSettings defaultSettings(const Session& session, const std::vector<Colormap>& colormaps);

/// The activation's thresholds, maps, magnitude, opacity and projection from `settings` (no
/// volumes): what the 3D view and the slices classify activity with.
FunctionalLayer activationLayer(const ViewSettings& settings,
                                const std::vector<Colormap>& colormaps);

/// The scene's appearance without its time point (the anatomy and `settings`), safe to build
/// on any thread: what picking hands to the engine.
Scene pickingScene(const Session& session, const ViewSettings& settings,
                   const std::vector<Colormap>& colormaps);

/// Ray-casting parameters of the settings (clip planes placed around the anatomy's centre).
RenderParams renderParamsFor(const Session& session, const ViewSettings& settings);

/// The picture options of `boldray render` that reproduce the view at `width`×`height`.
frontend::PictureOptions pictureOptions(const Session& session, const ViewSettings& settings,
                                        const CameraControl& camera,
                                        const std::vector<Colormap>& colormaps, int width,
                                        int height);

/// The view that `o` (a scene file's picture options, `render`'s words) describes, as settings
/// and camera: its look through a scene made from its appearance (as defaultSettings reads
/// one), its camera, step, clip planes, mode and time. Its layers and show-through are the
/// caller's (the command line's --overlay and --show-through take them).
void applyPictureOptions(const Session& session, const frontend::PictureOptions& o,
                         const std::vector<Colormap>& colormaps, ViewSettings& settings,
                         CameraControl& camera);

/// The `boldray render` command line that reproduces the view, output `view.png`: the load and
/// picture options through the schema's writer (frontend::optionsToWords).
std::string renderCommandLine(const Session& session, const ViewSettings& settings,
                              const CameraControl& camera, const std::vector<Colormap>& colormaps,
                              int width, int height);

}  // namespace boldray::viewer
