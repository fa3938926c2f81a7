#pragma once
// Plain data shared by every backend (OSPRay's *Shared.h): what to draw and how. Backends read
// the same numbers, so the reference and fast renderers agree by construction of their inputs.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "boldray/appearance/colormap.h"
#include "boldray/appearance/transfer_function.h"
#include "boldray/render/camera.h"
#include "boldray/volume/macrocell_grid.h"
#include "boldray/volume/volume.h"

namespace boldray {

/// The paper's three pipeline states.
enum class RenderMode { Structural, Functional, Combined };
std::string_view renderModeName(RenderMode mode);

/// The anatomy layer: volume, window, opacity and colour.
struct StructuralLayer {
  const Volume* volume = nullptr;
  Window window;
  double opacityScale = 0.1;  ///< peak opacity per one-voxel step
  const OpacityTable* opacity = nullptr;
  const Colormap* colormap = nullptr;
  /// Optional value ranges of `volume` for empty-space skipping; a backend that skips builds
  /// its own when this is empty.
  const MacrocellGrid* cells = nullptr;
  /// For colour (RGB) data: red, green and blue volumes (0–255, same grid as `volume`, which
  /// then holds the luminance). The colour stage uses these instead of `colormap`.
  std::array<const Volume*, 3> colourChannels{nullptr, nullptr, nullptr};
  bool hasColour() const { return colourChannels[0] != nullptr; }
  /// Gradient shading with a headlight: colour × shadeFactor(cos of the normal and the view).
  bool shading = false;
};

/// Gradient shading (Blinn-Phong with the light at the eye, two-sided): the factor on a
/// sample's colour for the cosine between its gradient and the ray.
struct Shading {
  static constexpr double kAmbient = 0.3, kDiffuse = 0.7, kSpecular = 0.3;
  static constexpr int kShininess = 20;
  /// Gradients much weaker than the window per mm count as flat: c = g·l / √(|g|² + ε²) with
  /// ε = kFlatFraction · window width / smallest spacing.
  static constexpr double kFlatFraction = 1e-3;
  /// ε of that rule for a window and the volume's smallest spacing.
  static double flatEpsilon(const Window& window, double minSpacingMm) {
    return kFlatFraction * (window.max - window.min) / minSpacingMm;
  }
};
inline double shadeFactor(double cosine) {
  const double c = cosine < 0 ? -cosine : cosine;
  double c4 = c * c;
  c4 *= c4;
  const double c16 = c4 * c4 * c4 * c4;
  return Shading::kAmbient + Shading::kDiffuse * c + Shading::kSpecular * c16 * c4;
}

/// How the activity layer meets the ray: composited sample by sample like the anatomy, or as
/// a maximum intensity projection (the largest activity along the ray, blended over the rest).
enum class Projection { Composite, Maximum };

/// The activity layer: activity = current − baseline, per world point.
struct FunctionalLayer {
  const Volume* current = nullptr;   ///< the time point being shown
  const Volume* baseline = nullptr;  ///< same grid as `current`
  /// Activity below this is transparent: |activity| with one colour map (the paper), positive
  /// activity when `negativeColormap` is set. +infinity hides that sign.
  double threshold = 0;
  /// Negative activation on its own (as FSLeyes shows ±): activity ≤ −negativeThreshold
  /// coloured by its magnitude with this map. Null: the paper's one map over |activity|.
  const Colormap* negativeColormap = nullptr;
  double negativeThreshold = 0;
  /// Transparent thresholds ("highlight, don't hide"): activity shows from this fraction of its
  /// sign's threshold, its opacity rising smoothly from 0 there to the full rule at the
  /// threshold. 1: a hard threshold (nothing below it shows).
  double thresholdFloor = 1;
  /// Dual coding: the activity's opacity from a second map (e.g. a z map) on its own grid,
  /// while colour shows the activity: opacity rises linearly from 0 at |map| = opacityLow to
  /// full at opacityHigh. Null: opacity from the activity's magnitude. Composite only.
  const Volume* opacityMap = nullptr;
  double opacityLow = 0, opacityHigh = 1;
  Projection projection = Projection::Composite;
  double maxMagnitude = 1;             ///< |activity| shown at full colour and opacity
  double opacityScale = 0.5;           ///< opacity per one-voxel step at full magnitude
  const Colormap* colormap = nullptr;  ///< over normalized magnitude (paper: red ramp)
  /// Optional precomputed current − baseline (the paper's future work): one trilinear sample
  /// instead of two. Same grid as `current`.
  const Volume* difference = nullptr;
  /// Optional ranges of current − baseline for empty-space skipping (as `cells` above).
  const MacrocellGrid* activityCells = nullptr;
  /// Names this time point's data (`difference`, else `current`, and `activityCells`) for a
  /// backend that keeps time points resident (the GPU): equal keys mean equal voxels until a
  /// SceneChange::Data. 0: unnamed (an interpolated time), so a backend uploads it afresh.
  std::uint64_t residentKey = 0;
  /// A fractional time point, for a backend that blends two time points itself (the GPU): each
  /// neighbour's data as `difference` (else `current`), `activityCells` and `residentKey` would
  /// be at that time point, and the weight of the later one (0: not between two). Null volumes:
  /// not available (a run converted on demand); `current`, `difference` and `activityCells`
  /// always hold the interpolated time, which the other backends draw.
  struct Neighbour {
    const Volume* volume = nullptr;
    const MacrocellGrid* cells = nullptr;
    std::uint64_t residentKey = 0;
  };
  std::array<Neighbour, 2> blend{};
  double blendWeight = 0;
};

/// The activity rules every backend follows (the GPU shader mirrors these): which threshold
/// applies to a value, whether it shows, and how a sign is hidden.
/// The threshold of `activity`'s sign: negative activity has its own with a negative map.
inline double thresholdFor(const FunctionalLayer& layer, double activity) {
  return layer.negativeColormap && activity < 0 ? layer.negativeThreshold : layer.threshold;
}
/// The magnitude from which activity of `activity`'s sign shows: its threshold, or with a
/// transparent threshold that fraction of it (a hidden sign's +infinity stays +infinity).
inline double visibleFrom(const FunctionalLayer& layer, double activity) {
  const double t = thresholdFor(layer, activity);
  return layer.thresholdFloor < 1 && t < std::numeric_limits<double>::infinity()
             ? t * layer.thresholdFloor
             : t;
}
/// Whether one activity value shows: its magnitude reaches `visibleFrom` and is not 0.
inline bool activityShows(const FunctionalLayer& layer, double activity) {
  const double magnitude = activity < 0 ? -activity : activity;
  return magnitude >= visibleFrom(layer, activity) && magnitude != 0;
}
/// A transparent threshold's opacity factor at `magnitude` (at most the full-colour magnitude:
/// values past it are drawn as at it) for a sign's `threshold`: smoothstep from 0 at
/// threshold·floor to 1 at the threshold; 1 at and above it, and for a hard threshold.
inline double thresholdFade(double magnitude, double threshold, double floor) {
  if (floor >= 1 || !(magnitude < threshold)) return 1;
  const double low = threshold * floor;
  const double s = std::clamp((magnitude - low) / (threshold - low), 0.0, 1.0);
  return s * s * (3 - 2 * s);
}
/// Whether any activity in [low, high] can show (empty-space skipping, framing): the extremes
/// decide, since both rules are monotonic in the magnitude.
inline bool activityCanShow(const FunctionalLayer& layer, double low, double high) {
  return activityShows(layer, high) || activityShows(layer, low);
}
/// Dual coding's opacity factor for the opacity map's value at a point: linear from 0 at
/// |value| = opacityLow to 1 at opacityHigh; 0 for NaN (outside the map, no data).
inline double opacityRamp(const FunctionalLayer& layer, double value) {
  if (!(value == value)) return 0;
  const double magnitude = value < 0 ? -value : value;
  if (!(layer.opacityHigh > layer.opacityLow)) return magnitude >= layer.opacityHigh ? 1 : 0;
  return std::clamp((magnitude - layer.opacityLow) / (layer.opacityHigh - layer.opacityLow), 0.0,
                    1.0);
}
/// Classify and colour of one activity value (stages 3 and 4): nothing below `visibleFrom`;
/// else opacity = opacityScale · w · thresholdFade(m · maxMagnitude) and the sign's colour map
/// at m, with m = min(1, |activity| / maxMagnitude) and w = m, or with an opacity map
/// `opacityRamp(opacityValue)` (the map sampled at the same point). Colour not yet weighted by
/// opacity.
struct ActivityColour {
  double alpha = 0;
  Rgb colour;
};
ActivityColour classifyActivity(const FunctionalLayer& layer, double activity,
                                double opacityValue = 0);
/// Hides a sign by making its threshold +infinity (the one encoding of "not shown").
void showSigns(FunctionalLayer& layer, bool positive, bool negative);

/// How an overlay layer meets what the layers below it give at a sample (its opacity a and
/// colour c, both of this sample, step-corrected; below: premultiplied colour P and opacity A).
enum class LayerBlend {
  Over,  ///< P = a·c + (1 − a)·P, A = a + (1 − a)·A: stacked translucent layers (default)
  Add,   ///< P += a·c, A += a: MRIcroGL's additive blending
  Max,   ///< where a > A: P = a·c, A = a — the more opaque of the layer and what is below
};
std::string_view layerBlendName(LayerBlend blend);

/// Blends one layer's sample (opacity `a`, colour `colour` not weighted by it) into what the
/// layers below give at the sample (premultiplied colour `r, g, b` and opacity `alpha`). Every
/// backend follows this rule (the GPU shader mirrors it).
template <typename Real>
inline void blendLayer(LayerBlend blend, Real a, Real cr, Real cg, Real cb, Real& r, Real& g,
                       Real& b, Real& alpha) {
  switch (blend) {
    case LayerBlend::Over: {
      const Real keep = Real(1) - a;
      r = a * cr + keep * r, g = a * cg + keep * g, b = a * cb + keep * b;
      alpha = a + keep * alpha;
      return;
    }
    case LayerBlend::Add:
      r += a * cr, g += a * cg, b += a * cb;
      alpha += a;
      return;
    case LayerBlend::Max:
      if (a > alpha) r = a * cr, g = a * cg, b = a * cb, alpha = a;
      return;
  }
}

/// One overlay layer: a 3D map (a z map, a second contrast, a region's probability) shown by
/// the activity's rules, or a label image (an atlas, a region of interest) shown by a colour per
/// label. Each is placed in world space by its own header and sampled on its own grid.
struct OverlayLayer {
  /// A map: the activity rules (thresholds, signs, maps, fade) over the map's values, which are
  /// `map.difference` (and `map.current`, for its grid). Unused for labels.
  FunctionalLayer map;
  /// Labels: each voxel the index (1…) of its label's colour in `labelColours`, 0 where nothing
  /// shows (another label, outside an outline); sampled at the nearest voxel, since labels do
  /// not interpolate. Null: a map.
  const Volume* labels = nullptr;
  const std::vector<Rgb>* labelColours = nullptr;  ///< entry 0 unused
  double labelOpacity = 0.5;                       ///< opacity per one-voxel step of a label
  LayerBlend blend = LayerBlend::Over;
  /// Value ranges of the layer's volume (a map's values, the labels' indices) for skipping.
  const MacrocellGrid* cells = nullptr;

  const Volume* volume() const { return labels ? labels : map.difference; }
};

/// The label index at `posVoxel` of a label layer: the nearest voxel's (as nibabel's
/// `round(inv(affine) @ p)`), 0 outside the lattice.
int labelIndexAt(const Volume& labels, Vec3 posVoxel);

/// A layer's opacity and colour (not weighted by opacity) at world point `posWorld`: a map
/// sampled trilinearly and classified by the activity's rules, or a label's colour at the nearest
/// voxel. Zero opacity outside the layer's lattice.
ActivityColour classifyOverlay(const OverlayLayer& layer, Vec3 posWorld);

/// Whether a map layer's value at `posWorld` passes its thresholds (`activityShows`, the run's
/// rule): what show-through looks for in a layer, as in the run. Never a label layer's: an atlas
/// region is not activation.
bool overlayMapShows(const OverlayLayer& layer, Vec3 posWorld);

/// Whether `overlays` hold a map layer that can show (show-through looks for its activity).
bool anyOverlayMap(const std::vector<OverlayLayer>& overlays);

/// At most this many overlay layers in a scene.
inline constexpr int kMaxOverlays = 8;

/// Activation that shows through the anatomy (`Scene::showThroughMm`): along a ray whose first
/// supra-threshold activity lies at most that deep below the tissue's surface (the ray's first
/// sample where the anatomy shows), the anatomy in front of that activity and within it (up to
/// the sample where the ray leaves it) may reach only the opacity `veil(depth)` — it still draws
/// the surface, shaded, but the rest of the tissue lets the activity through — and the deeper
/// the activity, the thicker that veil, so depth reads as how veiled the activation looks. Rays
/// with no such activity draw as without it, to the bit; everything behind is drawn as usual.
struct ShowThrough {
  static constexpr double kNearVeil = 0.1;  ///< at the surface
  static constexpr double kFarVeil = 0.6;   ///< at the depth limit
  /// The opacity the anatomy in front may reach over activity `depthMm` below the surface.
  static double veil(double depthMm, double limitMm) {
    return kNearVeil + (kFarVeil - kNearVeil) * std::clamp(depthMm / limitMm, 0.0, 1.0);
  }
  /// What of a front sample's opacity `alpha` (step-corrected) keeps the ray's opacity,
  /// `accumulated` so far, at most `veil`: the factor on its opacity and colour.
  static double keep(double alpha, double accumulated, double veil) {
    if (!(alpha > 0)) return 1;
    const double allowed = accumulated >= veil ? 0.0 : (veil - accumulated) / (1 - accumulated);
    return alpha > allowed ? allowed / alpha : 1.0;
  }
};

/// Everything a backend draws, in this order at every sample: the anatomy and the run's
/// activity (their colours added, as the paper's colouring stage), then each overlay in turn
/// over what is below it by its `blend` (the last on top, as FSLeyes and NiiVue stack them).
struct Scene {
  StructuralLayer anatomy;
  FunctionalLayer functional;
  std::vector<OverlayLayer> overlays;
  /// Activation shown through the anatomy down to this depth below its surface, mm (ShowThrough);
  /// 0: off. Composited activity only (not a MIP).
  double showThroughMm = 0;
};

/// A clip plane in world space: it removes the points p with normalWorld·p > offsetMm.
struct ClipPlane {
  Vec3 normalWorld{1, 0, 0};
  double offsetMm = 0;
  bool operator==(const ClipPlane&) const = default;
};

/// How to cast the rays.
struct RenderParams {
  RenderMode mode = RenderMode::Structural;
  double stepVoxels = 1.0;        ///< sample spacing in units of the structural min spacing
  double terminateAt = 0.99;      ///< early ray termination once opacity reaches this
  bool opacityCorrection = true;  ///< α' = 1 − (1 − α)^stepVoxels
  Rgb background{0, 0, 0};
  /// Up to 3 clip planes. Each removes its side; with `cutaway`, only the region all of them
  /// remove is cut out (a wedge or corner, MRIcroGL's cutaway).
  std::vector<ClipPlane> clipPlanes;
  bool cutaway = false;
  /// Every field: a field added later is compared too (the fast renderer reuses last frame's
  /// tiles only for the same camera and parameters).
  bool operator==(const RenderParams&) const = default;
};

/// The samples k of a ray (at tFirst + k·step) that the clip planes leave: those in
/// [first, last] when `keepInside`, else those outside it.
struct SampleWindow {
  std::int64_t first = std::numeric_limits<std::int64_t>::min();
  std::int64_t last = std::numeric_limits<std::int64_t>::max();
  bool keepInside = true;
  bool keeps(std::int64_t k) const { return (k >= first && k <= last) == keepInside; }
};
/// Both renderers take the clip test from here, so they keep exactly the same samples.
SampleWindow clipSamples(const RenderParams& params, const Ray& ray, double tFirstMm,
                         double stepMm);

}  // namespace boldray
