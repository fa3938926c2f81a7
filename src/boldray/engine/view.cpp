#include "boldray/engine/view.h"

#include <cstdio>

#include "boldray/engine/study.h"
#include "boldray/util/error.h"

namespace boldray::engine {

RenderParams renderParams(const ViewOptions& o, RenderMode mode) {
  RenderParams p;
  p.mode = mode;
  p.stepVoxels = o.stepVoxels;
  p.terminateAt = o.terminateAt;
  p.opacityCorrection = o.opacityCorrection;
  p.background = o.background;
  if (!(o.stepVoxels >= 0.05 && o.stepVoxels <= 16))
    throw Error("--step: " + std::to_string(o.stepVoxels) + " is outside 0.05..16");
  if (o.clipPlanes.size() > 3) throw Error("--clip: at most 3 planes");
  for (const ClipPlaneSpec& c : o.clipPlanes) {
    if (!(length(c.normal) > 0)) throw Error("--clip: the normal must not be zero");
    p.clipPlanes.push_back({normalize(c.normal), c.offsetMm / length(c.normal)});
  }
  p.cutaway = o.cutaway;
  if (o.cutaway && o.clipPlanes.empty()) throw Error("--cutaway needs --clip planes");
  return p;
}

OrbitCamera framingCamera(const SphereWorld& framed, double aspect, const ViewOptions& o) {
  OrbitCamera camera = OrbitCamera::fitting(framed.centreWorld, framed.radiusMm, aspect);
  camera.azimuthDeg = o.azimuthDeg;
  camera.elevationDeg = o.elevationDeg;
  camera.zoom = o.zoom;
  camera.panRightMm = o.panRightMm;
  camera.panUpMm = o.panUpMm;
  return camera;
}

View makeView(const ViewOptions& o, const Study& study, const Scene&, RenderMode mode) {
  View v;
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw Error("--size: " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is outside 1..16384 each");
  v.width = o.width;
  v.height = o.height;
  v.params = renderParams(o, mode);
  v.camera = framingCamera(study.framedSphereWorld(), static_cast<double>(v.width) / v.height, o);
  return v;
}

std::pair<int, int> parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1 || w > 16384 || h > 16384)
    throw Error("--size: '" + text + "' is not WIDTHxHEIGHT (1..16384 each, e.g. 512x512)");
  return {w, h};
}

}  // namespace boldray::engine
