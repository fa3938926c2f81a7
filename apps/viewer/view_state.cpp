#include "view_state.h"

#include <algorithm>
#include <cmath>

#include "boldray/engine/view.h"
#include "boldray/frontend/command_line.h"

namespace boldray::viewer {
namespace {

int colormapIndex(const std::vector<Colormap>& colormaps, const std::string& name) {
  for (std::size_t i = 0; i < colormaps.size(); ++i)
    if (colormaps[i].name() == name) return static_cast<int>(i);
  return 0;
}

/// Single-quoted for a POSIX shell (a path may hold spaces or quotes).
std::string shellQuoted(const std::string& text) {
  if (!text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./=+,:") == std::string::npos)
    return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

OrbitCamera orbitCamera(const CameraControl& c, const SphereWorld& framed, int width, int height) {
  engine::ViewOptions o;
  o.azimuthDeg = c.azimuthDeg;
  o.elevationDeg = c.elevationDeg;
  o.zoom = c.zoom;
  o.panRightMm = c.panRightMm;
  o.panUpMm = c.panUpMm;
  return engine::framingCamera(framed, double(width) / std::max(height, 1), o);
}

void orbitByDrag(CameraControl& c, double dx, double dy) {
  constexpr double kDegreesPerPixel = 0.4;
  c.azimuthDeg = std::remainder(c.azimuthDeg + kDegreesPerPixel * dx, 360.0);
  c.elevationDeg = std::clamp(c.elevationDeg + kDegreesPerPixel * dy, -89.9, 89.9);
}

void panByDrag(CameraControl& c, const OrbitCamera& camera, int viewHeight, double dx, double dy) {
  // Millimetres per pixel in the plane of the orbit centre.
  const double mmPerPixel = 2 * camera.distanceMm / camera.zoom *
                            std::tan(0.5 * camera.fovYDeg * 3.14159265358979 / 180) /
                            std::max(viewHeight, 1);
  c.panRightMm -= dx * mmPerPixel;
  c.panUpMm += dy * mmPerPixel;
}

void zoomByWheel(CameraControl& c, double notches) {
  c.zoom = std::clamp(c.zoom * std::pow(1.1, notches), 0.05, 50.0);
}

namespace {

/// Settings showing `scene` (one of `session`'s study) at its most active time point.
ViewSettings settingsOfScene(const Session& session, const Scene& scene,
                             const std::vector<Colormap>& colormaps) {
  ViewSettings s;
  s.mode = session.hasFunctional() ? RenderMode::Combined : RenderMode::Structural;
  s.time = session.mostActiveTime;
  s.modelMap = session.study->model() != nullptr;  // as `render --glm` shows it
  if (s.modelMap) s.modelShown = engine::modelShownOf(session.load);
  s.window = scene.anatomy.window;
  s.anatomyOpacity = scene.anatomy.opacityScale;
  s.functionalOpacity = scene.functional.opacityScale;
  s.threshold = scene.functional.threshold;
  s.maxMagnitude = scene.functional.maxMagnitude;
  s.anatomyColormap = colormapIndex(colormaps, scene.anatomy.colormap->name());
  s.functionalColormap = colormapIndex(colormaps, scene.functional.colormap->name());
  s.negativeColormap = scene.functional.negativeColormap
                           ? colormapIndex(colormaps, scene.functional.negativeColormap->name())
                           : -1;
  s.negativeThreshold = scene.functional.negativeThreshold;
  s.opacityLow = scene.functional.opacityLow;
  s.opacityHigh = scene.functional.opacityHigh;
  s.transparentThreshold = scene.functional.thresholdFloor < 1;
  if (s.transparentThreshold) s.transparentFloor = scene.functional.thresholdFloor;
  return s;
}

}  // namespace

ViewSettings defaultSettings(const Session& session, const std::vector<Colormap>& colormaps) {
  return settingsOfScene(session, session.resources->scene, colormaps);
}

void applyPictureOptions(const Session& session, const frontend::PictureOptions& o,
                         const std::vector<Colormap>& colormaps, ViewSettings& s,
                         CameraControl& c) {
  const engine::AppearanceOptions& a = o.appearance;
  engine::AppearanceOptions look = a;
  look.overlays.clear();                   // the caller's
  look.sign = engine::ActivitySign::Both;  // a hidden sign's threshold reads +infinity: shown below
  const auto resources = session.study->makeScene(look, 0);
  ViewSettings from = settingsOfScene(session, resources->scene, colormaps);
  from.layers = s.layers, from.showThroughMm = s.showThroughMm;
  from.time = s.time, from.mode = s.mode, from.modelMap = s.modelMap,
  from.modelShown = s.modelShown;
  s = from;
  s.showPositive = a.sign != engine::ActivitySign::Negative;
  s.showNegative = a.sign != engine::ActivitySign::Positive;
  s.shading = a.shading;
  s.maximumProjection = a.projection == Projection::Maximum;
  const engine::ViewOptions v = o.view.resolve();
  c.azimuthDeg = v.azimuthDeg, c.elevationDeg = v.elevationDeg, c.zoom = v.zoom;
  c.panRightMm = v.panRightMm, c.panUpMm = v.panUpMm;
  s.stepVoxels = v.stepVoxels;
  s.opacityCorrection = v.opacityCorrection;
  // Clip planes as the panel holds them: a normal by azimuth and elevation, an offset from the
  // anatomy's centre (renderParamsFor's inverse).
  s.clipPlanes = {};
  const Vec3 centre = session.data().anatomy.grid.centreWorld();
  for (std::size_t i = 0; i < v.clipPlanes.size() && i < s.clipPlanes.size(); ++i) {
    const Vec3 n = normalize(v.clipPlanes[i].normal);
    const double degrees = 180 / 3.14159265358979;
    s.clipPlanes[i] = {true, std::atan2(n.x, n.y) * degrees,
                       std::asin(std::clamp(n.z, -1.0, 1.0)) * degrees,
                       v.clipPlanes[i].offsetMm / length(v.clipPlanes[i].normal) - dot(n, centre)};
  }
  s.cutaway = v.cutaway;
  if (o.shot.mode && (session.hasFunctional() || *o.shot.mode == RenderMode::Structural))
    s.mode = *o.shot.mode;
  if (o.shot.time && session.hasFunctional()) {
    const double t = std::clamp(*o.shot.time, 0.0, double(session.timePoints() - 1));
    s.time = static_cast<std::int64_t>(std::floor(t));
    s.timeFraction = t - std::floor(t);
    s.modelMap = false;
  }
}

FunctionalLayer activationLayer(const ViewSettings& s, const std::vector<Colormap>& colormaps) {
  FunctionalLayer f;
  const bool plusMinus = s.negativeColormap >= 0;
  f.threshold = s.threshold;
  f.negativeColormap =
      plusMinus ? &colormaps[static_cast<std::size_t>(s.negativeColormap)] : nullptr;
  f.negativeThreshold = s.negativeThreshold;
  // With one map over |activity| there are no signs to hide.
  showSigns(f, s.showPositive || !plusMinus, s.showNegative || !plusMinus);
  f.thresholdFloor = s.transparentThreshold ? s.transparentFloor : 1;
  f.opacityLow = s.opacityLow;
  f.opacityHigh = s.opacityHigh;
  f.projection = s.maximumProjection ? Projection::Maximum : Projection::Composite;
  f.maxMagnitude = s.maxMagnitude;
  f.opacityScale = s.functionalOpacity;
  f.colormap = &colormaps[static_cast<std::size_t>(s.functionalColormap)];
  return f;
}

Scene pickingScene(const Session& session, const ViewSettings& s,
                   const std::vector<Colormap>& colormaps) {
  Scene scene;
  scene.anatomy = session.resources->scene.anatomy;  // the worker changes only the activity
  scene.anatomy.window = s.window;
  scene.anatomy.opacityScale = s.anatomyOpacity;
  scene.anatomy.shading = s.shading;
  scene.anatomy.colormap = &colormaps[static_cast<std::size_t>(s.anatomyColormap)];
  scene.functional = activationLayer(s, colormaps);
  scene.functional.opacityMap = session.resources->scene.functional.opacityMap;  // the load's
  return scene;
}

namespace {

Vec3 clipNormal(const ViewClipPlane& p) {
  const double az = p.azimuthDeg * 3.14159265358979 / 180,
               el = p.elevationDeg * 3.14159265358979 / 180;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

}  // namespace

RenderParams renderParamsFor(const Session& session, const ViewSettings& s) {
  RenderParams params;
  params.mode = s.mode;
  params.stepVoxels = s.stepVoxels;
  params.opacityCorrection = s.opacityCorrection;
  for (const ViewClipPlane& p : s.clipPlanes)
    if (p.enabled) {
      const Vec3 centre = session.data().anatomy.grid.centreWorld();
      const Vec3 n = clipNormal(p);
      params.clipPlanes.push_back({n, dot(n, centre) + p.offsetMm});
    }
  params.cutaway = s.cutaway && !params.clipPlanes.empty();
  return params;
}

frontend::PictureOptions pictureOptions(const Session& session, const ViewSettings& s,
                                        const CameraControl& c,
                                        const std::vector<Colormap>& colormaps, int width,
                                        int height) {
  const auto mapName = [&](int index) { return colormaps[static_cast<std::size_t>(index)].name(); };
  frontend::PictureOptions o;
  engine::AppearanceOptions& a = o.appearance;
  a.window = std::pair(s.window.min, s.window.max);
  a.anatomyColormap = mapName(s.anatomyColormap);
  a.anatomyOpacity = s.anatomyOpacity;
  a.shading = s.shading;
  for (const ViewLayer& layer : s.layers)
    if (layer.visible) a.overlays.push_back(layer.options);
  a.showThroughMm = s.showThroughMm;
  engine::ViewOptions v;
  v.width = width;
  v.height = height;
  v.azimuthDeg = c.azimuthDeg;
  v.elevationDeg = c.elevationDeg;
  v.zoom = c.zoom;
  v.panRightMm = c.panRightMm;
  v.panUpMm = c.panUpMm;
  v.stepVoxels = s.stepVoxels;
  v.opacityCorrection = s.opacityCorrection;
  if (std::any_of(s.clipPlanes.begin(), s.clipPlanes.end(), [](auto& p) { return p.enabled; })) {
    const RenderParams params = renderParamsFor(session, s);
    for (const ClipPlane& p : params.clipPlanes)
      v.clipPlanes.push_back({p.normalWorld, p.offsetMm});
    v.cutaway = params.cutaway;
  }
  o.view = frontend::CliViewOptions::from(v);
  // The study's run (a live run has no file of its own), not the load's path.
  o.shot.mode = session.hasFunctional() ? s.mode : RenderMode::Structural;
  if (session.hasFunctional()) {
    if (!s.modelMap) o.shot.time = static_cast<double>(s.time) + s.timeFraction;
    a.threshold = s.threshold;
    a.maxActivity = s.maxMagnitude;
    a.functionalOpacity = s.functionalOpacity;
    a.functionalColormap = mapName(s.functionalColormap);
    if (s.negativeColormap >= 0) {
      a.negativeColormap = mapName(s.negativeColormap);
      a.negativeThreshold = s.negativeThreshold;
      if (!s.showPositive || !s.showNegative)
        a.sign = s.showPositive ? engine::ActivitySign::Positive : engine::ActivitySign::Negative;
    } else {
      a.negativeColormap = "none";
    }
    if (s.transparentThreshold) {
      a.thresholdMode = engine::ThresholdMode::Transparent;
      a.transparentFloor = s.transparentFloor;
    }
    if (!session.load.opacityMapPath.empty())
      a.opacityRange = std::pair(s.opacityLow, s.opacityHigh);
    if (s.maximumProjection) a.projection = Projection::Maximum;
  }
  return o;
}

std::string renderCommandLine(const Session& session, const ViewSettings& s, const CameraControl& c,
                              const std::vector<Colormap>& colormaps, int width, int height) {
  // The options as the schema writes them (only what differs from render's defaults).
  std::vector<std::string> words = frontend::optionsToWords(
      session.load.glm ? engine::withModelShown(session.load, s.modelShown) : session.load);
  const std::vector<std::string> picture =
      frontend::optionsToWords(pictureOptions(session, s, c, colormaps, width, height));
  words.insert(words.end(), picture.begin(), picture.end());
  std::string line = "boldray render";
  for (const std::string& w : words) line += " " + shellQuoted(w);
  return line + " -o view.png";
}

}  // namespace boldray::viewer
