// Highway compiles this file once per SIMD target (foreach_target.h re-includes it).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "boldray/backends/cpu/fast_kernel.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "boldray/backends/cpu/fast_kernel.h"
#include "boldray/backends/cpu/reference_stages.h"

HWY_BEFORE_NAMESPACE();
namespace boldray::cpu::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;

/// A ray's sample positions in one volume's voxel space: p(k) = first + k·step.
struct Line {
  float first[3];
  float step[3];
};

Line lineInVolume(const Mat4& voxelFromWorld, const Ray& ray, double tFirstMm, double stepMm) {
  const Vec3 p = voxelFromWorld.transformPoint(ray.originWorld + ray.directionWorld * tFirstMm);
  const Vec3 d = voxelFromWorld.transformVector(ray.directionWorld * stepMm);
  return {{static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)},
          {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)}};
}

/// Trilinear samples at p(k), k = k0 + lane; `inside` is false outside the voxel box.
HWY_INLINE VF sampleTrilinear(const KernelVolume& vol, const Line& line, VF k, MF& inside) {
  const DF df;
  const DI di;
  VF frac[3];
  VI index[3];
  inside = hn::FirstN(df, hn::Lanes(df));
  for (int a = 0; a < 3; ++a) {
    const VF p = hn::MulAdd(k, hn::Set(df, line.step[a]), hn::Set(df, line.first[a]));
    const float last = static_cast<float>(vol.dims[a] - 1);
    inside = hn::And(inside,
                     hn::And(hn::Ge(p, hn::Set(df, -0.5f)), hn::Le(p, hn::Set(df, last + 0.5f))));
    const VF clamped = hn::Min(hn::Max(p, hn::Zero(df)), hn::Set(df, last));
    const VF floor = hn::Floor(clamped);
    frac[a] = hn::Sub(clamped, floor);
    index[a] = hn::ConvertTo(di, floor);
  }
  const float* v = vol.voxels;
  VI base, dx, dy, dz;
  if (vol.bricked) {
    // Brick (i >> 3), place in brick (i & 7); the apron holds every +1 neighbour.
    const VI seven = hn::Set(di, 7);
    const VI brick =
        hn::Add(hn::ShiftRight<3>(index[0]),
                hn::Mul(hn::Set(di, vol.bricks[0]),
                        hn::Add(hn::ShiftRight<3>(index[1]),
                                hn::Mul(hn::Set(di, vol.bricks[1]), hn::ShiftRight<3>(index[2])))));
    const VI local = hn::Add(hn::And(index[0], seven),
                             hn::Add(hn::Mul(hn::And(index[1], seven), hn::Set(di, 9)),
                                     hn::Mul(hn::And(index[2], seven), hn::Set(di, 81))));
    base = hn::Add(hn::Mul(brick, hn::Set(di, 729)), local);
    dx = hn::Set(di, 1);
    dy = hn::Set(di, 9);
    dz = hn::Set(di, 81);
  } else {
    const VI strideY = hn::Set(di, vol.dims[0]);
    const VI strideZ = hn::Set(di, vol.dims[0] * vol.dims[1]);
    base = hn::Add(index[0], hn::Add(hn::Mul(index[1], strideY), hn::Mul(index[2], strideZ)));
    // The +1 neighbour, or 0 at the last voxel (clamp to edge); bricks store it in the apron.
    VI next[3];
    for (int a = 0; a < 3; ++a)
      next[a] = hn::Sub(hn::Min(hn::Add(index[a], hn::Set(di, 1)), hn::Set(di, vol.dims[a] - 1)),
                        index[a]);
    dx = next[0], dy = hn::Mul(next[1], strideY), dz = hn::Mul(next[2], strideZ);
  }
  auto lerp = [](VF a, VF b, VF t) { return hn::MulAdd(t, hn::Sub(b, a), a); };
  const VF c00 =
      lerp(hn::GatherIndex(df, v, base), hn::GatherIndex(df, v, hn::Add(base, dx)), frac[0]);
  const VI b10 = hn::Add(base, dy);
  const VF c10 =
      lerp(hn::GatherIndex(df, v, b10), hn::GatherIndex(df, v, hn::Add(b10, dx)), frac[0]);
  const VI b01 = hn::Add(base, dz);
  const VF c01 =
      lerp(hn::GatherIndex(df, v, b01), hn::GatherIndex(df, v, hn::Add(b01, dx)), frac[0]);
  const VI b11 = hn::Add(b10, dz);
  const VF c11 =
      lerp(hn::GatherIndex(df, v, b11), hn::GatherIndex(df, v, hn::Add(b11, dx)), frac[0]);
  return lerp(lerp(c00, c10, frac[1]), lerp(c01, c11, frac[1]), frac[2]);
}

/// Classify + colour for a packet: adds the layer's opacity and weighted colour where `on`.
HWY_INLINE void addFromLut(const KernelLut& lut, VF position, MF on, VF& alpha, VF& r, VF& g,
                           VF& b) {
  const DF df;
  const DI di;
  const VI index =
      hn::Min(hn::Max(hn::NearestInt(position), hn::Zero(di)), hn::Set(di, kLutEntries - 1));
  alpha = hn::Add(alpha, hn::IfThenElseZero(on, hn::GatherIndex(df, lut.alpha.data(), index)));
  r = hn::Add(r, hn::IfThenElseZero(on, hn::GatherIndex(df, lut.red.data(), index)));
  g = hn::Add(g, hn::IfThenElseZero(on, hn::GatherIndex(df, lut.green.data(), index)));
  b = hn::Add(b, hn::IfThenElseZero(on, hn::GatherIndex(df, lut.blue.data(), index)));
}

/// Gradient shading factors of a packet (as the reference's `shadingAt`): central differences
/// of the clamped trilinear interpolant at ±1 voxel, taken to world space, cosine with the ray.
HWY_NOINLINE VF shadeFactors(const KernelScene& sc, const Line& line, VF k, const Vec3& direction) {
  const DF df;
  MF ignored;
  VF gVoxel[3];
  for (int a = 0; a < 3; ++a) {
    Line plus = line, minus = line;
    plus.first[a] += 1;
    minus.first[a] -= 1;
    gVoxel[a] = hn::Mul(hn::Set(df, 0.5f), hn::Sub(sampleTrilinear(sc.anatomy, plus, k, ignored),
                                                   sampleTrilinear(sc.anatomy, minus, k, ignored)));
  }
  const float d[3] = {static_cast<float>(direction.x), static_cast<float>(direction.y),
                      static_cast<float>(direction.z)};
  VF dotL = hn::Zero(df), norm2 = hn::Set(df, sc.shadeEpsilon * sc.shadeEpsilon);
  for (int j = 0; j < 3; ++j) {
    VF w = hn::Mul(gVoxel[0], hn::Set(df, sc.voxelFromWorldLinear[0][j]));
    w = hn::MulAdd(gVoxel[1], hn::Set(df, sc.voxelFromWorldLinear[1][j]), w);
    w = hn::MulAdd(gVoxel[2], hn::Set(df, sc.voxelFromWorldLinear[2][j]), w);
    dotL = hn::MulAdd(w, hn::Set(df, d[j]), dotL);
    norm2 = hn::MulAdd(w, w, norm2);
  }
  const VF c = hn::Abs(hn::Div(dotL, hn::Sqrt(norm2)));
  VF c4 = hn::Mul(c, c);
  c4 = hn::Mul(c4, c4);
  const VF c8 = hn::Mul(c4, c4);
  const VF c20 = hn::Mul(hn::Mul(c8, c8), c4);
  VF f =
      hn::MulAdd(hn::Set(df, float(Shading::kDiffuse)), c, hn::Set(df, float(Shading::kAmbient)));
  f = hn::MulAdd(hn::Set(df, float(Shading::kSpecular)), c20, f);
  // A NaN gradient (NaN voxels nearby) shades as flat, as in the reference.
  return hn::IfThenElse(hn::IsNaN(f), hn::Set(df, float(Shading::kAmbient)), f);
}

/// First sample index past the invisible cell that sample k lies in, or k when it is visible.
HWY_INLINE std::int64_t skipEmpty(const KernelSkipGrid& skip, const Line& line, std::int64_t k) {
  if (!skip.visible) return k;
  const float s = static_cast<float>(skip.cellVoxels);
  std::int32_t cell[3];
  float p[3];
  for (int a = 0; a < 3; ++a) {
    p[a] = line.first[a] + static_cast<float>(k) * line.step[a];
    const auto c = static_cast<std::int32_t>(std::floor((p[a] + 0.5f) / s));
    cell[a] = std::clamp(c, 0, skip.cells[a] - 1);
  }
  if (skip.visible[cell[0] + skip.cells[0] * (cell[1] + skip.cells[1] * cell[2])]) return k;
  float exitK = 1e30f;
  for (int a = 0; a < 3; ++a) {
    if (line.step[a] == 0) continue;
    const float bound = (line.step[a] > 0 ? (cell[a] + 1) * s : cell[a] * s) - 0.5f;
    exitK = std::min(exitK, (bound - line.first[a]) / line.step[a]);
  }
  // Never skip a sample that might lie in the next cell: step back by a little.
  const auto next = static_cast<std::int64_t>(std::floor(exitK - 1e-3f)) + 1;
  return std::max(k + 1, next);
}

/// Whether any cell that samples [k, kLast] lie in carries `bit`: the cells of a straight segment
/// lie in the box spanned by the cells of its ends, so testing that box never misses one.
HWY_INLINE bool anyCellMarked(const KernelSkipGrid& skip, const Line& line, std::int64_t k,
                              std::int64_t kLast, std::uint8_t bit) {
  const float s = static_cast<float>(skip.cellVoxels);
  std::int32_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const float p0 = line.first[a] + static_cast<float>(k) * line.step[a];
    const float p1 = line.first[a] + static_cast<float>(kLast) * line.step[a];
    const auto c0 = static_cast<std::int32_t>(std::floor((std::min(p0, p1) + 0.5f) / s));
    const auto c1 = static_cast<std::int32_t>(std::floor((std::max(p0, p1) + 0.5f) / s));
    lo[a] = std::clamp(c0, 0, skip.cells[a] - 1);
    hi[a] = std::clamp(c1, 0, skip.cells[a] - 1);
  }
  for (std::int32_t z = lo[2]; z <= hi[2]; ++z)
    for (std::int32_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int32_t x = lo[0]; x <= hi[0]; ++x)
        if (skip.visible[x + skip.cells[0] * (y + skip.cells[1] * z)] & bit) return true;
  return false;
}

/// Casts one ray; returns the number of samples evaluated.
std::int64_t castRayPacketed(const KernelScene& sc, const Ray& ray, float* out) {
  const DF df;
  const std::size_t lanes = hn::Lanes(df);

  double accR = 0, accG = 0, accB = 0, transmitBefore = 1;
  std::int64_t evaluated = 0;
  const RaySegment seg = setupRay(ray, *sc.boxGrid);
  const std::int64_t samples = sampleCount(seg, sc.stepMm);
  if (samples > 0) {
    const double tFirst = seg.tEnterMm + 0.5 * sc.stepMm;
    const Line box = lineInVolume(sc.boxGrid->voxelFromWorld, ray, tFirst, sc.stepMm);
    const Line anat =
        sc.anatomyOn ? lineInVolume(sc.anatomy.voxelFromWorld, ray, tFirst, sc.stepMm) : Line{};
    const Line func =
        sc.functionalOn ? lineInVolume(sc.current.voxelFromWorld, ray, tFirst, sc.stepMm) : Line{};
    const VF iota = hn::Iota(df, 0.0f);
    const bool clipped = sc.clip && !sc.clip->clipPlanes.empty();
    SampleWindow clip = clipped ? clipSamples(*sc.clip, ray, tFirst, sc.stepMm) : SampleWindow{};
    // As floats the window's ends must stay exact integers: clamp them to the ray's samples.
    clip.first = std::clamp<std::int64_t>(clip.first, -1, samples);
    clip.last = std::clamp<std::int64_t>(clip.last, -1, samples);
    // Lane i ← lane i − 2^step, for the prefix product below (lanes below stay in place).
    using Indices = decltype(hn::SetTableIndices(df, static_cast<const std::int32_t*>(nullptr)));
    Indices shiftUp[5];
    {
      HWY_ALIGN std::int32_t idx[HWY_MAX_BYTES / sizeof(float)];
      for (std::size_t step = 0; step < 5; ++step) {
        const std::size_t shift = std::size_t{1} << step;
        for (std::size_t i = 0; i < lanes; ++i)
          idx[i] = static_cast<std::int32_t>(i >= shift ? i - shift : i);
        shiftUp[step] = hn::SetTableIndices(df, idx);
      }
    }
    std::int64_t k = 0;
    while (k < samples) {
      k = skipEmpty(sc.skip, box, k);
      if (k >= samples) break;
      const VF kv = hn::Add(iota, hn::Set(df, static_cast<float>(k)));
      VF alpha = hn::Zero(df), r = hn::Zero(df), g = hn::Zero(df), b = hn::Zero(df);
      if (sc.anatomyOn) {
        MF inside;
        const VF v = sampleTrilinear(sc.anatomy, anat, kv, inside);
        const MF on = hn::And(inside, hn::And(hn::Ge(v, hn::Set(df, sc.windowMin)),
                                              hn::Le(v, hn::Set(df, sc.windowMax))));
        const VF position =
            hn::Mul(hn::Sub(v, hn::Set(df, sc.windowMin)), hn::Set(df, sc.windowToLut));
        if (sc.shading && !hn::AllFalse(df, on)) {
          VF sr = hn::Zero(df), sg = hn::Zero(df), sb = hn::Zero(df);
          addFromLut(*sc.anatomyLut, position, on, alpha, sr, sg, sb);
          const VF f = shadeFactors(sc, anat, kv, ray.directionWorld);
          r = hn::MulAdd(sr, f, r);
          g = hn::MulAdd(sg, f, g);
          b = hn::MulAdd(sb, f, b);
        } else {
          addFromLut(*sc.anatomyLut, position, on, alpha, r, g, b);
        }
      }
      const std::size_t count = static_cast<std::size_t>(
          std::min<std::int64_t>(static_cast<std::int64_t>(lanes), samples - k));
      if (sc.functionalOn &&
          (!sc.skip.activityMarked ||
           anyCellMarked(sc.skip, box, k, k + static_cast<std::int64_t>(count) - 1,
                         KernelSkipGrid::kActivityVisible))) {
        MF inside;
        VF activity;
        if (sc.difference.voxels) {
          activity = sampleTrilinear(sc.difference, func, kv, inside);
        } else {
          MF insideBase;
          const VF cur = sampleTrilinear(sc.current, func, kv, inside);
          activity = hn::Sub(cur, sampleTrilinear(sc.baseline, func, kv, insideBase));
        }
        const VF magnitude = hn::Abs(activity);
        const VF position = hn::Min(hn::Mul(magnitude, hn::Set(df, sc.magnitudeToLut)),
                                    hn::Set(df, float(kLutEntries - 1)));
        if (sc.negativeLut) {  // ±: each sign its own threshold and table
          const VF zero = hn::Zero(df);
          const MF positive = hn::And(
              inside, hn::And(hn::Gt(activity, zero), hn::Ge(activity, hn::Set(df, sc.threshold))));
          const MF negative =
              hn::And(inside, hn::And(hn::Lt(activity, zero),
                                      hn::Ge(magnitude, hn::Set(df, sc.negativeThreshold))));
          addFromLut(*sc.functionalLut, position, positive, alpha, r, g, b);
          addFromLut(*sc.negativeLut, position, negative, alpha, r, g, b);
        } else {
          const MF on = hn::And(inside, hn::And(hn::Ge(magnitude, hn::Set(df, sc.threshold)),
                                                hn::Gt(magnitude, hn::Zero(df))));
          addFromLut(*sc.functionalLut, position, on, alpha, r, g, b);
        }
      }
      if (clipped) {  // the samples the clip planes remove add nothing
        const VF first = hn::Set(df, static_cast<float>(clip.first));
        const VF last = hn::Set(df, static_cast<float>(clip.last));
        MF inWindow = hn::And(hn::Ge(kv, first), hn::Le(kv, last));
        if (!clip.keepInside) inWindow = hn::Not(inWindow);
        alpha = hn::IfThenElseZero(inWindow, alpha);
        r = hn::IfThenElseZero(inWindow, r);
        g = hn::IfThenElseZero(inWindow, g);
        b = hn::IfThenElseZero(inWindow, b);
      }
      evaluated += static_cast<std::int64_t>(count);
      if (hn::AllFalse(df, hn::Gt(alpha, hn::Zero(df)))) {  // nothing visible: next packet
        k += static_cast<std::int64_t>(lanes);
        continue;
      }
      // Composite the packet front to back without a per-lane loop: transmittance through the
      // lanes is an exclusive prefix product of (1 − α), 4 steps for 16 lanes.
      const VF one = hn::Set(df, 1.0f);
      VF inclusive = hn::Sub(one, hn::Min(alpha, one));
      for (std::size_t s = 1, step = 0; s < lanes; s *= 2, ++step)
        inclusive = hn::Mul(
            inclusive,
            hn::IfThenElse(hn::FirstN(df, s), one, hn::TableLookupLanes(inclusive, shiftUp[step])));
      const VF exclusive = lanes > 1 ? hn::IfThenElse(hn::FirstN(df, 1), one,
                                                      hn::TableLookupLanes(inclusive, shiftUp[0]))
                                     : one;
      const VF transmit = hn::Set(df, static_cast<float>(transmitBefore));
      MF valid = hn::FirstN(df, count);
      std::size_t last = count - 1;
      // Early termination inside the packet: the first lane whose accumulated opacity reaches
      // terminateAt is the last one composited, exactly as a sequential loop would stop.
      const MF reached = hn::And(
          valid, hn::Ge(hn::Sub(one, hn::Mul(transmit, inclusive)), hn::Set(df, sc.terminateAt)));
      bool done = false;
      if (!hn::AllFalse(df, reached)) {
        last = static_cast<std::size_t>(hn::FindFirstTrue(df, reached));
        valid = hn::FirstN(df, last + 1);
        done = true;
      }
      const VF weight = hn::IfThenElseZero(valid, hn::Mul(transmit, exclusive));
      accR += hn::GetLane(hn::SumOfLanes(df, hn::Mul(weight, r)));
      accG += hn::GetLane(hn::SumOfLanes(df, hn::Mul(weight, g)));
      accB += hn::GetLane(hn::SumOfLanes(df, hn::Mul(weight, b)));
      transmitBefore *= hn::ExtractLane(inclusive, last);
      if (done) break;
      k += static_cast<std::int64_t>(lanes);
    }
  }
  out[0] = static_cast<float>(accR + transmitBefore * sc.background.r);
  out[1] = static_cast<float>(accG + transmitBefore * sc.background.g);
  out[2] = static_cast<float>(accB + transmitBefore * sc.background.b);
  out[3] = static_cast<float>(1.0 - transmitBefore);
  return evaluated;
}

void RenderTileImpl(const KernelScene& sc, int x0, int y0, int x1, int y1, Frame& frame) {
  std::int64_t samples = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      samples +=
          castRayPacketed(sc, sc.camera.rayThroughPixel(x + 0.5, y + 0.5), frame.pixel(x, y));
  if (sc.sampleCounter) sc.sampleCounter->fetch_add(samples, std::memory_order_relaxed);
}

const char* TargetNameImpl() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace boldray::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace boldray::cpu {

HWY_EXPORT(RenderTileImpl);
HWY_EXPORT(TargetNameImpl);

namespace {
/// BOLDRAY_SIMD=avx2|sse4|scalar caps the SIMD target (for measuring; default: the best).
const bool kTargetsCapped = [] {
  const char* cap = std::getenv("BOLDRAY_SIMD");
  if (!cap) return false;
  const std::string c = cap;
  std::int64_t disable = 0;
  if (c == "avx2" || c == "sse4" || c == "scalar") disable |= HWY_AVX3 | HWY_AVX3_DL;
  if (c == "sse4" || c == "scalar") disable |= HWY_AVX2;
  if (c == "scalar") disable |= HWY_SSE4 | HWY_SSSE3;
  hwy::DisableTargets(disable);
  return true;
}();
}  // namespace

void renderTile(const KernelScene& scene, int x0, int y0, int x1, int y1, Frame& frame) {
  HWY_DYNAMIC_DISPATCH(RenderTileImpl)(scene, x0, y0, x1, y1, frame);
}

const char* simdTargetName() {
  return HWY_DYNAMIC_DISPATCH(TargetNameImpl)();
}

}  // namespace boldray::cpu
#endif
