#include "view_state.h"

#include <algorithm>
#include <cmath>
#include <sstream>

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

OrbitCamera orbitCamera(const CameraControl& c, const Grid& anatomy, int width, int height) {
  OrbitCamera camera = OrbitCamera::fitting(anatomy, double(width) / std::max(height, 1));
  camera.azimuthDeg = c.azimuthDeg;
  camera.elevationDeg = c.elevationDeg;
  camera.zoom = c.zoom;
  camera.panRightMm = c.panRightMm;
  camera.panUpMm = c.panUpMm;
  return camera;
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
  s.anatomyColormap = colormapIndex(colormaps, "gray");
  s.functionalColormap = colormapIndex(colormaps, "red");
  return s;
}

Scene sceneFor(const Session& session, const ViewSettings& s,
               const std::vector<Colormap>& colormaps) {
  Scene scene = session.resources->scene;
  scene.anatomy.window = s.window;
  scene.anatomy.opacityScale = s.anatomyOpacity;
  scene.anatomy.colormap = &colormaps[static_cast<std::size_t>(s.anatomyColormap)];
  scene.functional.threshold = s.threshold;
  scene.functional.maxMagnitude = s.maxMagnitude;
  scene.functional.opacityScale = s.functionalOpacity;
  scene.functional.colormap = &colormaps[static_cast<std::size_t>(s.functionalColormap)];
  return scene;
}

std::string renderCommandLine(const Session& session, const ViewSettings& s, const CameraControl& c,
                              const std::vector<Colormap>& colormaps, int width, int height) {
  std::ostringstream out;
  out.precision(6);
  const cli::LoadOptions& load = session.load;
  out << "boldray render --anat " << shellQuoted(load.anatPath);
  if (!load.funcPath.empty()) {
    out << " --func " << shellQuoted(load.funcPath) << " --time " << s.time;
    if (load.storage == TimePointStorage::OnDemand) out << " --storage ondemand";
    if (load.align != "header") out << " --align " << load.align;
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
  out << " --step " << s.stepVoxels;
  if (!s.opacityCorrection) out << " --no-opacity-correction";
  out << " -o view.png";
  return out.str();
}

}  // namespace boldray::viewer
