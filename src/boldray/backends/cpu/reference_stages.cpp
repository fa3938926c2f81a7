#include "boldray/backends/cpu/reference_stages.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace boldray::cpu {

RaySegment setupRay(const Ray& ray, const Grid& grid) {
  // An affine map keeps the ray parameter: the same t is a world distance (mm) before and
  // after mapping origin and direction into voxel space.
  return segmentInBox(grid.voxelFromWorld.transformPoint(ray.originWorld),
                      grid.voxelFromWorld.transformVector(ray.directionWorld), grid);
}

RaySegment segmentInBox(Vec3 o, Vec3 d, const Grid& grid) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = -0.5, hi = static_cast<double>(grid.dims[a]) - 0.5;
    if (d[a] == 0) {
      if (o[a] < lo || o[a] > hi) return {};
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t1 > t0)) return {};
  return {true, t0, t1};
}

std::int64_t sampleCount(const RaySegment& segment, double stepMm) {
  if (!segment.hit) return 0;
  // Samples k = 0, 1, … with tEnter + (k + ½)·step < tExit.
  return static_cast<std::int64_t>(std::ceil((segment.tExitMm - segment.tEnterMm) / stepMm - 0.5));
}

Resampled resample(const Scene& scene, RenderMode mode, Vec3 posWorld) {
  Resampled s;
  if (mode != RenderMode::Functional && scene.anatomy.volume) {
    const Grid& g = scene.anatomy.volume->grid;
    const Vec3 posVoxel = g.voxelFromWorld.transformPoint(posWorld);
    s.anatomyInside = sampleTrilinear(*scene.anatomy.volume, posVoxel, s.anatomy);
    if (s.anatomyInside && scene.anatomy.hasColour()) {
      double c[3] = {0, 0, 0};
      for (int i = 0; i < 3; ++i) sampleTrilinear(*scene.anatomy.colourChannels[i], posVoxel, c[i]);
      s.anatomyColour = {static_cast<float>(c[0] / 255), static_cast<float>(c[1] / 255),
                         static_cast<float>(c[2] / 255)};
    }
  }
  const FunctionalLayer& f = scene.functional;
  if (mode != RenderMode::Structural && f.current && f.baseline) {
    const Vec3 posVoxel = f.current->grid.voxelFromWorld.transformPoint(posWorld);
    double current = 0, baseline = 0;
    if (f.difference)
      sampleTrilinear(*f.difference, posVoxel, s.activity);
    else if (sampleTrilinear(*f.current, posVoxel, current) &&
             sampleTrilinear(*f.baseline, posVoxel, baseline))
      s.activity = current - baseline;
    if (f.opacityMap && s.activity != 0) {
      const Grid& g = f.opacityMap->grid;
      if (!sampleTrilinear(*f.opacityMap, g.voxelFromWorld.transformPoint(posWorld),
                           s.opacityValue))
        s.opacityValue = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return s;
}

double shadingAt(const StructuralLayer& layer, Vec3 posWorld, Vec3 directionWorld) {
  const Volume& v = *layer.volume;
  const Mat4& voxelFromWorld = v.grid.voxelFromWorld;
  const Vec3 p = voxelFromWorld.transformPoint(posWorld);
  auto at = [&](Vec3 q) {
    for (int a = 0; a < 3; ++a) q[a] = std::clamp(q[a], 0.0, double(v.grid.dims[a] - 1));
    double value = 0;
    sampleTrilinear(v, q, value);
    return value;
  };
  Vec3 gVoxel;
  for (int a = 0; a < 3; ++a) {
    Vec3 plus = p, minus = p;
    plus[a] += 1;
    minus[a] -= 1;
    gVoxel[a] = 0.5 * (at(plus) - at(minus));
  }
  // d/dworld = (d voxel / d world)ᵀ · d/dvoxel.
  Vec3 gWorld;
  for (int j = 0; j < 3; ++j)
    gWorld[j] = voxelFromWorld.m[0][j] * gVoxel[0] + voxelFromWorld.m[1][j] * gVoxel[1] +
                voxelFromWorld.m[2][j] * gVoxel[2];
  const double epsilon = Shading::flatEpsilon(layer.window, v.grid.minSpacingMm());
  const double cosine =
      dot(gWorld, directionWorld) / std::sqrt(dot(gWorld, gWorld) + epsilon * epsilon);
  return std::isfinite(cosine) ? shadeFactor(cosine) : shadeFactor(0);
}

ClassifiedSample classifyStructural(const StructuralLayer& layer, double value,
                                    const Rgb& sampledColour) {
  // NaN ("no data") fails `contains` and stays transparent.
  if (!layer.window.contains(value)) return {};
  const double t = layer.window.normalize(value);
  return {layer.opacityScale * layer.opacity->lookup(t),
          layer.hasColour() ? sampledColour : layer.colormap->lookup(t)};
}

ClassifiedSample classifyFunctional(const FunctionalLayer& layer, double activity,
                                    double opacityValue) {
  // The rule of every backend.
  const ActivityColour c = classifyActivity(layer, activity, opacityValue);
  return {c.alpha, c.colour};
}

void composite(Accumulator& acc, const Rgb& premultiplied, double alpha) {
  const double transmit = 1.0 - acc.alpha;
  acc.r += transmit * premultiplied.r;
  acc.g += transmit * premultiplied.g;
  acc.b += transmit * premultiplied.b;
  acc.alpha += transmit * alpha;
}

namespace {

/// The ray's first run of samples (as marchRay takes them) where activity shows — the run's
/// (with `run`) or a map layer's: its first sample and the sample past it; {−1, −1} when none
/// does.
std::pair<std::int64_t, std::int64_t> firstActivityRun(const Scene& scene, const Ray& ray,
                                                       double tEnterMm, double stepMm,
                                                       std::int64_t samples,
                                                       const SampleWindow& clip, bool run) {
  std::int64_t first = -1;
  for (std::int64_t k = 0; k < samples; ++k) {
    const double t = tEnterMm + (static_cast<double>(k) + 0.5) * stepMm;
    const Vec3 posWorld = ray.originWorld + ray.directionWorld * t;
    bool shows = false;
    if (clip.keeps(k)) {
      shows = run && activityShows(scene.functional,
                                   resample(scene, RenderMode::Functional, posWorld).activity);
      for (const OverlayLayer& layer : scene.overlays)
        shows = shows || overlayMapShows(layer, posWorld);
    }
    if (shows && first < 0) first = k;
    if (!shows && first >= 0) return {first, k};
  }
  return {first, first < 0 ? -1 : samples};
}

/// The pipeline along one ray; `visit(tMm, acc)` sees the accumulation after every sample that
/// added opacity.
template <class Visit>
Accumulator marchRay(const Scene& scene, const RenderParams& params, const Ray& ray, Visit visit) {
  Accumulator acc;
  const Volume* box =
      params.mode == RenderMode::Functional ? scene.functional.current : scene.anatomy.volume;
  if (!box) return acc;
  const RaySegment seg = setupRay(ray, box->grid);
  if (!seg.hit) return acc;
  const Volume* spacingSource = scene.anatomy.volume ? scene.anatomy.volume : box;
  const double stepMm = params.stepVoxels * spacingSource->grid.minSpacingMm();
  const double stepRatio = params.opacityCorrection ? params.stepVoxels : 1.0;
  const bool anatomyOn = params.mode != RenderMode::Functional;
  // A maximum intensity projection of the activity is taken separately (see castRay).
  const bool functionalOn =
      params.mode != RenderMode::Structural && scene.functional.projection == Projection::Composite;
  if (!anatomyOn && !functionalOn && scene.overlays.empty()) return acc;
  const SampleWindow clip = clipSamples(params, ray, seg.tEnterMm + 0.5 * stepMm, stepMm);

  // Samples at the middle of each step: t = tEnter + (k + ½)·step.
  const std::int64_t samples = sampleCount(seg, stepMm);
  // Show-through: the anatomy in front of the first activity is veiled (ShowThrough).
  const bool showThrough =
      scene.showThroughMm > 0 && anatomyOn && (functionalOn || anyOverlayMap(scene.overlays));
  const auto [firstActive, pastActive] =
      showThrough ? firstActivityRun(scene, ray, seg.tEnterMm, stepMm, samples, clip, functionalOn)
                  : std::pair<std::int64_t, std::int64_t>{-1, -1};
  double veil = -1;  // set at the first tissue sample in front of the activity
  for (std::int64_t k = 0; k < samples; ++k) {
    if (!clip.keeps(k)) continue;
    const double t = seg.tEnterMm + (static_cast<double>(k) + 0.5) * stepMm;
    const Vec3 posWorld = ray.originWorld + ray.directionWorld * t;
    const Resampled s = resample(scene, params.mode, posWorld);
    // Colours of the layers add at the colouring stage (paper: multiple properties per point).
    double alpha = 0;
    Rgb premultiplied;
    auto add = [&](const ClassifiedSample& c) {
      const double a = correctOpacity(c.alpha, stepRatio);
      alpha += a;
      premultiplied.r += static_cast<float>(a * c.colour.r);
      premultiplied.g += static_cast<float>(a * c.colour.g);
      premultiplied.b += static_cast<float>(a * c.colour.b);
    };
    if (anatomyOn && s.anatomyInside) {
      ClassifiedSample c = classifyStructural(scene.anatomy, s.anatomy, s.anatomyColour);
      if (scene.anatomy.shading && c.alpha > 0) {
        const auto f = static_cast<float>(shadingAt(scene.anatomy, posWorld, ray.directionWorld));
        c.colour = {c.colour.r * f, c.colour.g * f, c.colour.b * f};
      }
      if (k < pastActive && c.alpha > 0) {
        if (veil < 0) {
          const double depthMm = static_cast<double>(firstActive - k) * stepMm;
          veil = depthMm <= scene.showThroughMm ? ShowThrough::veil(depthMm, scene.showThroughMm)
                                                : 1.0;
        }
        const double keep = ShowThrough::keep(correctOpacity(c.alpha, stepRatio), acc.alpha, veil);
        if (keep < 1) {  // the corrected opacity scaled: the sample weighs `keep` of itself
          const double a = correctOpacity(c.alpha, stepRatio) * keep;
          alpha += a;
          premultiplied.r += static_cast<float>(a * c.colour.r);
          premultiplied.g += static_cast<float>(a * c.colour.g);
          premultiplied.b += static_cast<float>(a * c.colour.b);
          c.alpha = 0;
        }
      }
      if (c.alpha > 0) add(c);
    }
    if (functionalOn && s.activity != 0)
      add(classifyFunctional(scene.functional, s.activity, s.opacityValue));
    // The overlays in turn, each by its blend over what the layers below give here.
    for (const OverlayLayer& layer : scene.overlays) {
      const ActivityColour c = classifyOverlay(layer, posWorld);
      if (c.alpha <= 0) continue;
      double r = premultiplied.r, g = premultiplied.g, b = premultiplied.b;
      blendLayer<double>(layer.blend, correctOpacity(c.alpha, stepRatio), c.colour.r, c.colour.g,
                         c.colour.b, r, g, b, alpha);
      premultiplied = {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
    }
    if (alpha <= 0) continue;
    composite(acc, premultiplied, std::min(alpha, 1.0));
    visit(t, acc);
    if (acc.alpha >= params.terminateAt) break;
  }
  return acc;
}

}  // namespace

double maximumActivity(const Scene& scene, const RenderParams& params, const Ray& ray) {
  const FunctionalLayer& f = scene.functional;
  if (params.mode == RenderMode::Structural || !f.current || !f.baseline) return 0;
  const RaySegment seg = setupRay(ray, f.current->grid);
  if (!seg.hit) return 0;
  const Volume* spacingSource = scene.anatomy.volume ? scene.anatomy.volume : f.current;
  const double stepMm = params.stepVoxels * spacingSource->grid.minSpacingMm();
  const SampleWindow clip = clipSamples(params, ray, seg.tEnterMm + 0.5 * stepMm, stepMm);
  // The largest activity of each sign, then whichever of the two shows more.
  double highest = 0, lowest = 0;
  const std::int64_t samples = sampleCount(seg, stepMm);
  for (std::int64_t k = 0; k < samples; ++k) {
    if (!clip.keeps(k)) continue;
    const double t = seg.tEnterMm + (static_cast<double>(k) + 0.5) * stepMm;
    const double a =
        resample(scene, RenderMode::Functional, ray.originWorld + ray.directionWorld * t).activity;
    highest = std::max(highest, a);
    lowest = std::min(lowest, a);
  }
  const double positive = classifyFunctional(f, highest).alpha;
  const double negative = classifyFunctional(f, lowest).alpha;
  if (positive == 0 && negative == 0) return 0;
  return positive >= negative ? highest : lowest;
}

void blendMaximum(Accumulator& acc, const FunctionalLayer& layer, double activity) {
  const ClassifiedSample c = classifyFunctional(layer, activity);
  if (c.alpha <= 0) return;
  const double a = std::min(c.alpha, 1.0), keep = 1 - a;
  acc.r = a * c.colour.r + keep * acc.r;
  acc.g = a * c.colour.g + keep * acc.g;
  acc.b = a * c.colour.b + keep * acc.b;
  acc.alpha = a + keep * acc.alpha;
}

Accumulator castRay(const Scene& scene, const RenderParams& params, const Ray& ray) {
  Accumulator acc = marchRay(scene, params, ray, [](double, const Accumulator&) {});
  if (scene.functional.projection == Projection::Maximum)
    blendMaximum(acc, scene.functional, maximumActivity(scene, params, ray));
  return acc;
}

std::optional<double> pickDepthMm(const Scene& scene, const RenderParams& params, const Ray& ray) {
  const double finalAlpha = castRay(scene, params, ray).alpha;
  if (finalAlpha < 0.02) return std::nullopt;  // nothing visible along the ray
  std::optional<double> depth;
  marchRay(scene, params, ray, [&](double t, const Accumulator& acc) {
    if (!depth && acc.alpha >= 0.5 * finalAlpha) depth = t;
  });
  return depth;
}

}  // namespace boldray::cpu
