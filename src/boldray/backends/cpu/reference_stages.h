#pragma once
// The paper's pipeline as named stages (docs/architecture.md): ray setup, resample, classify,
// colour, composite. Scalar and double precision: the reference that faster paths are checked
// against.

#include <optional>

#include "boldray/render/camera.h"
#include "boldray/render/scene.h"

namespace boldray::cpu {

/// Stage 1 output: the part of a ray inside the volume box, as world distances along it.
struct RaySegment {
  bool hit = false;
  double tEnterMm = 0, tExitMm = 0;
};

/// Stage 1 — ray setup: intersects `ray` with the voxel box [-0.5, n-0.5]³ of `grid`
/// (an oriented box in world space), slab by slab in the grid's voxel space.
RaySegment setupRay(const Ray& ray, const Grid& grid);
/// The same, with the ray already in the grid's voxel space (origin and direction mapped by
/// `voxelFromWorld`; t stays a world distance).
RaySegment segmentInBox(Vec3 originVoxel, Vec3 directionVoxel, const Grid& grid);

/// Number of samples on a segment: k = 0, 1, … at tEnter + (k + ½)·step, while before tExit.
std::int64_t sampleCount(const RaySegment& segment, double stepMm);

/// Stage 2 output: the values of every layer at one world point.
struct Resampled {
  bool anatomyInside = false;
  double anatomy = 0;
  Rgb anatomyColour;        ///< RGB data only: the voxel colour at the point, 0–1
  double activity = 0;      ///< current − baseline; 0 outside the functional box ("no data")
  double opacityValue = 0;  ///< dual coding: the opacity map here (NaN outside it)
};

/// Stage 2 — resample: trilinear at `posWorld` in each volume's own voxel space.
Resampled resample(const Scene& scene, RenderMode mode, Vec3 posWorld);

/// Gradient shading of the anatomy at `posWorld` seen along `directionWorld`: the gradient
/// by central differences (±1 voxel, positions clamped into the lattice) taken to world space,
/// then `shadeFactor` of its cosine with the ray (Shading's flat-gradient rule).
double shadingAt(const StructuralLayer& layer, Vec3 posWorld, Vec3 directionWorld);

/// Stage 3 + 4 output: a sample's opacity and colour, colour not yet weighted by opacity.
struct ClassifiedSample {
  double alpha = 0;
  Rgb colour;
};

/// Stages 3 and 4 for the anatomy: window, Gaussian opacity × scale, colour map.
/// For RGB data the colour is the sampled voxel colour (`sampledColour`), not the colour map.
ClassifiedSample classifyStructural(const StructuralLayer& layer, double value,
                                    const Rgb& sampledColour = {});
/// Stages 3 and 4 for the activity: threshold, magnitude, colour map × magnitude opacity.
/// `opacityValue`: the opacity map at the point (dual coding), when the layer has one.
ClassifiedSample classifyFunctional(const FunctionalLayer& layer, double activity,
                                    double opacityValue = 0);

/// Running front-to-back accumulation of one ray.
struct Accumulator {
  double r = 0, g = 0, b = 0;  ///< associated (opacity-weighted) colour
  double alpha = 0;
};

/// Stage 5 — composite one sample of associated colour `premultiplied` and opacity `alpha`:
/// C += (1 − A)·c, A += (1 − A)·α (paper, eq. 1–2).
void composite(Accumulator& acc, const Rgb& premultiplied, double alpha);

/// Maximum intensity projection of the activity along `ray` (inside the functional box and the
/// clip planes): the largest positive or most negative activity, whichever classifies more
/// opaque; 0 when neither shows.
double maximumActivity(const Scene& scene, const RenderParams& params, const Ray& ray);
/// Blends a projected activity over what the ray composited: C = α·c + (1 − α)·C.
void blendMaximum(Accumulator& acc, const FunctionalLayer& layer, double activity);

/// The whole pipeline for one ray.
Accumulator castRay(const Scene& scene, const RenderParams& params, const Ray& ray);

/// Picking (the viewer's click in 3D): the distance along `ray` at which its opacity reaches
/// half of its final value — the surface the eye sees there; empty when the ray shows nothing.
std::optional<double> pickDepthMm(const Scene& scene, const RenderParams& params, const Ray& ray);

}  // namespace boldray::cpu
