#pragma once
// Multiplanar slices through the crosshair and the readout under it: axial, coronal and
// sagittal planes of world space (RAS+ mm), the anatomy windowed in gray and the supra-
// threshold activity on top (nearest functional voxel, as FSLeyes shows it by default).

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "view_state.h"

namespace boldray::viewer {

enum class SliceAxis { Axial, Coronal, Sagittal };

/// A slice's pixel lattice in world space: pixel (px, py) has its centre at
/// `originWorld + px·uWorld + py·vWorld`.
struct SlicePlane {
  SliceAxis axis = SliceAxis::Axial;
  Vec3 originWorld, uWorld, vWorld;
  int width = 1, height = 1;
};

/// The plane through `crosshairWorld` that spans the anatomy's world box. Screen right is the
/// patient's right in neurological display (left on the left), the patient's left when
/// `radiological`; anterior and superior are up; sagittal slices have anterior on the left.
SlicePlane slicePlane(const Grid& anatomy, SliceAxis axis, Vec3 crosshairWorld, bool radiological,
                      int maxPixels = 256);
Vec3 worldAtPixel(const SlicePlane& plane, double px, double py);
/// Pixel coordinates of the projection of `world` onto the plane.
std::array<double, 2> pixelOfWorld(const SlicePlane& plane, Vec3 world);
/// The orientation letters at the plane's left, right, top and bottom edges.
std::array<char, 4> edgeLetters(const SlicePlane& plane);

/// A slice split by what changes it: the windowed anatomy (changes with the crosshair and the
/// window) and, per pixel, the nearest functional voxel, so that a new time point only
/// recolours the overlay.
struct SliceLayers {
  SlicePlane plane;
  std::vector<std::uint8_t> anatomyRgba;      ///< rows top to bottom
  std::vector<std::int64_t> functionalIndex;  ///< per pixel; −1 outside the run (or none)
};
SliceLayers sliceLayers(const Session& session, const ViewSettings& settings,
                        const std::vector<Colormap>& colormaps, const SlicePlane& plane);
/// A cluster to outline in the slices: the functional voxels whose label is `label`.
struct SliceHighlight {
  const std::vector<std::int32_t>* labels = nullptr;  ///< per functional voxel; null: none
  std::int32_t label = 0;
};
/// The anatomy with the supra-threshold activity of `settings.time` over it, then the overlay
/// layers `overlays` (the scene's, bottom first: a map where it shows, a label in its colour at
/// its opacity), RGBA8; the highlighted cluster outlined in yellow.
std::vector<std::uint8_t> compositeSlice(const SliceLayers& layers, const Session& session,
                                         const ViewSettings& settings,
                                         const std::vector<Colormap>& colormaps,
                                         const SliceHighlight& highlight = {},
                                         const std::vector<OverlayLayer>& overlays = {});

/// What lies under the crosshair.
struct Readout {
  Vec3 world;
  bool anatomyInside = false;
  std::array<std::int64_t, 3> anatomyVoxel{};
  double anatomyValue = 0;  ///< trilinear
  bool functionalInside = false;
  std::array<std::int64_t, 3> functionalVoxel{};
  std::int64_t functionalIndex = -1;  ///< linear index of the nearest functional voxel
  double functionalValue = 0;         ///< at the time point (NaN for a model's map)
  double activity = 0;                ///< value − baseline (a model's map: % signal change)
  double z = std::numeric_limits<double>::quiet_NaN();  ///< a model's z there, else NaN
};
Readout readoutAt(const Session& session, Vec3 world, std::int64_t time);

/// Nearest voxel of a grid to a world point (the engine's rule).
using engine::nearestVoxel;

}  // namespace boldray::viewer
