#include "boldray/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace boldray {
namespace {
constexpr double kDegree = std::numbers::pi / 180.0;
}

namespace {

/// The distance at which a sphere of `radius` fits the narrower of the two fields of view, with
/// a small margin.
double fittingDistance(const OrbitCamera& c, double radius, double aspect) {
  const double halfY = 0.5 * c.fovYDeg * kDegree;
  const double halfX = std::atan(std::tan(halfY) * aspect);
  return 1.02 * radius / std::sin(std::min(halfX, halfY));
}

}  // namespace

OrbitCamera OrbitCamera::fitting(const Grid& grid, double aspect) {
  OrbitCamera c;
  c.targetWorld = grid.centreWorld();
  double radius = 0;
  for (const Vec3& corner : grid.cornersWorld())
    radius = std::max(radius, length(corner - c.targetWorld));
  c.distanceMm = fittingDistance(c, radius, aspect);
  return c;
}

OrbitCamera OrbitCamera::fitting(Vec3 centreWorld, double radiusMm, double aspect) {
  OrbitCamera c;
  c.targetWorld = centreWorld;
  c.distanceMm = fittingDistance(c, radiusMm, aspect);
  return c;
}

CameraFrame cameraFrame(const OrbitCamera& camera, int width, int height) {
  CameraFrame f;
  f.width = width;
  f.height = height;
  f.aspect = static_cast<double>(width) / static_cast<double>(height);
  f.tanHalfFovY = std::tan(0.5 * camera.fovYDeg * kDegree);
  const double az = camera.azimuthDeg * kDegree;
  const double el = std::clamp(camera.elevationDeg, -89.9, 89.9) * kDegree;
  // Direction from target to eye.
  const Vec3 toEye{std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
  f.forwardWorld = toEye * -1.0;
  f.rightWorld = normalize(cross(f.forwardWorld, Vec3{0, 0, 1}));
  f.upWorld = cross(f.rightWorld, f.forwardWorld);
  const Vec3 target =
      camera.targetWorld + f.rightWorld * camera.panRightMm + f.upWorld * camera.panUpMm;
  const double zoom = camera.zoom > 0 ? camera.zoom : 1.0;
  f.eyeWorld = target + toEye * (camera.distanceMm / zoom);
  return f;
}

Ray CameraFrame::rayThroughPixel(double x, double y) const {
  const double ndcX = (2.0 * x / width - 1.0) * tanHalfFovY * aspect;
  const double ndcY = (1.0 - 2.0 * y / height) * tanHalfFovY;
  return {eyeWorld, normalize(forwardWorld + rightWorld * ndcX + upWorld * ndcY)};
}

}  // namespace boldray
