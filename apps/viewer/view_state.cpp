#include "view_state.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "boldray/engine/view.h"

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

ViewSettings defaultSettings(const Session& session, const std::vector<Colormap>& colormaps) {
  const Scene& scene = session.resources->scene;
  ViewSettings s;
  s.mode = session.hasFunctional() ? RenderMode::Combined : RenderMode::Structural;
  s.time = session.mostActiveTime;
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

Scene sceneFor(const Session& session, const ViewSettings& s,
               const std::vector<Colormap>& colormaps) {
  Scene scene = pickingScene(session, s, colormaps);
  const FunctionalLayer& f = session.resources->scene.functional;
  // What the time point sets (the render thread keeps these current).
  scene.functional.current = f.current;
  scene.functional.baseline = f.baseline;
  scene.functional.difference = f.difference;
  scene.functional.activityCells = f.activityCells;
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

std::string renderCommandLine(const Session& session, const ViewSettings& s, const CameraControl& c,
                              const std::vector<Colormap>& colormaps, int width, int height) {
  std::ostringstream out;
  out.precision(6);
  const engine::LoadOptions& load = session.load;
  out << "boldray render --anat " << shellQuoted(load.anatPath);
  if (!load.funcPath.empty()) {
    out << " --func " << shellQuoted(load.funcPath) << " --time "
        << static_cast<double>(s.time) + s.timeFraction;
    const ActivitySpec& a = load.activity;
    if (!load.blocks.empty()) {
      out << " --blocks " << load.blocks[0];
      for (std::size_t i = 1; i < load.blocks.size(); ++i) out << ',' << load.blocks[i];
    }
    if (!load.eventsPath.empty()) out << " --events " << shellQuoted(load.eventsPath);
    if (!load.opacityMapPath.empty())
      out << " --opacity-from " << shellQuoted(load.opacityMapPath) << " --opacity-range "
          << s.opacityLow << ',' << s.opacityHigh;
    if (!load.blocks.empty() || !load.eventsPath.empty())
      if (load.hrfLagSeconds != 6) out << " --hrf-lag " << load.hrfLagSeconds;
    if (a.baseline == BaselineKind::Rolling) out << " --rolling " << a.rollingWindow;
    if (a.measure != ActivityMeasure::Difference)
      out << " --measure " << engine::nameOf(engine::measureNames(), a.measure);
    if (a.smoothing != TemporalSmoothing::None)
      out << " --smooth-time " << engine::nameOf(engine::smoothingNames(), a.smoothing)
          << " --smooth-width " << a.smoothingWidth;
    if (load.clusters.minVoxels > 1)
      out << " --cluster-size " << load.clusters.minVoxels << " --cluster-connectivity "
          << load.clusters.connectivity << (load.clusters.wholeRun ? " --cluster-run" : "");
    if (s.negativeColormap >= 0) {
      out << " --neg-cmap " << colormaps[static_cast<std::size_t>(s.negativeColormap)].name()
          << " --neg-threshold " << s.negativeThreshold;
      if (!s.showPositive || !s.showNegative)
        out << " --sign " << (s.showPositive ? "positive" : "negative");
    } else {
      out << " --neg-cmap none";
    }
    if (s.transparentThreshold)
      out << " --threshold-mode transparent --transparent-floor " << s.transparentFloor;
    if (s.maximumProjection) out << " --func-render mip";
    if (load.storage == TimePointStorage::OnDemand) out << " --storage ondemand";
    if (load.align != engine::Alignment::Header)
      out << " --align " << engine::nameOf(engine::alignmentNames(), load.align);
    if (load.baselineVolumes != 1) out << " --baseline " << load.baselineVolumes;
    out << " --threshold " << s.threshold << " --max-activity " << s.maxMagnitude
        << " --func-opacity " << s.functionalOpacity << " --func-cmap "
        << colormaps[static_cast<std::size_t>(s.functionalColormap)].name();
  }
  out << " --mode " << renderModeName(s.mode) << " --window " << s.window.min << ',' << s.window.max
      << " --opacity " << s.anatomyOpacity << " --cmap "
      << colormaps[static_cast<std::size_t>(s.anatomyColormap)].name() << " --size " << width << 'x'
      << height << " --azimuth " << c.azimuthDeg << " --elevation " << c.elevationDeg << " --zoom "
      << c.zoom;
  if (c.panRightMm != 0 || c.panUpMm != 0) out << " --pan " << c.panRightMm << ',' << c.panUpMm;
  if (s.shading) out << " --shading";
  out << " --step " << s.stepVoxels;
  const RenderParams params = renderParamsFor(session, s);
  for (const ClipPlane& p : params.clipPlanes)
    out << " --clip " << p.normalWorld.x << ',' << p.normalWorld.y << ',' << p.normalWorld.z << ','
        << p.offsetMm;
  if (params.cutaway) out << " --cutaway";
  if (!s.opacityCorrection) out << " --no-opacity-correction";
  out << " -o view.png";
  return out.str();
}

}  // namespace boldray::viewer
