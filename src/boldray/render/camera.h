#pragma once
// The orbit camera (azimuth, elevation, zoom, pan) with perspective projection, and the ray
// through each pixel, in world space (RAS+ mm).

#include "boldray/util/math.h"
#include "boldray/volume/volume.h"

namespace boldray {

/// A ray in world space: `originWorld + t·directionWorld`, t in mm (direction unit length).
struct Ray {
  Vec3 originWorld;
  Vec3 directionWorld;
};

/// Orbit camera around `targetWorld`. Azimuth 0, elevation 0 looks from anterior (+A) towards
/// posterior with superior up, so the patient's left is on the image's right; azimuth 90 looks
/// from the patient's right side. Elevation > 0 looks from above.
struct OrbitCamera {
  Vec3 targetWorld;         ///< orbit centre, mm
  double distanceMm = 500;  ///< eye to target at zoom 1
  double azimuthDeg = 0;    ///< rotation about the world S axis
  double elevationDeg = 0;  ///< angle above the axial plane, clamped to ±89.9
  double zoom = 1;          ///< > 1 moves closer (distance / zoom)
  double panRightMm = 0;    ///< target shift along the image's right, mm
  double panUpMm = 0;       ///< target shift along the image's up, mm
  double fovYDeg = 30;      ///< vertical field of view
  bool operator==(const OrbitCamera&) const = default;

  /// A camera that frames the whole voxel box of `grid` in an image of the given aspect.
  static OrbitCamera fitting(const Grid& grid, double aspect);
  /// A camera that frames the sphere of `radiusMm` around `centreWorld` at the given aspect.
  static OrbitCamera fitting(Vec3 centreWorld, double radiusMm, double aspect);
};

/// The camera's basis for one image size: everything a backend needs to make rays.
struct CameraFrame {
  Vec3 eyeWorld;
  Vec3 forwardWorld, rightWorld, upWorld;  ///< unit vectors
  double tanHalfFovY = 0;
  double aspect = 1;  ///< width / height
  int width = 0, height = 0;

  /// The ray through pixel (x, y) (pixel centres at +0.5; y down from the top row).
  Ray rayThroughPixel(double x, double y) const;
};

/// Eye, basis and projection of `camera` for a `width`×`height` image.
CameraFrame cameraFrame(const OrbitCamera& camera, int width, int height);

}  // namespace boldray
