// Highway compiles this file once per SIMD target (foreach_target.h re-includes it).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "boldray/backends/cpu/fast_kernel.cpp"
// foreach_target.h must come first, then the per-target headers: not sorted.
// clang-format off
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
#include "boldray/backends/cpu/kernel_sampling-inl.h"
// clang-format on
#if HWY_ARCH_WASM
#include <wasm_simd128.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "boldray/backends/cpu/fast_kernel.h"
#include "boldray/backends/cpu/reference_stages.h"
#include "boldray/volume/bricked_volume.h"

HWY_BEFORE_NAMESPACE();
namespace boldray::cpu::HWY_NAMESPACE {
// The ray setup's double vectors (`dv`): Highway's, or where Highway 1.0.3 has none (WASM) the
// few operations it takes on WASM SIMD128's f64x2, the instructions Highway would emit.
#if HWY_HAVE_FLOAT64
namespace dv = hn;
using DD = hn::ScalableTag<double>;
using VD = hn::Vec<DD>;
using DH = hn::Rebind<float, DD>;
#elif HWY_ARCH_WASM
namespace dv {
struct DD {};
struct DH {};  // two floats, demoted from a VD
struct VD {
  v128_t v;
};
struct MD {
  v128_t v;
};
struct VH {
  v128_t v;
};
inline std::size_t Lanes(DD) {
  return 2;
}
inline VD Set(DD, double x) {
  return {wasm_f64x2_splat(x)};
}
inline VD Zero(DD d) {
  return Set(d, 0.0);
}
inline VD LoadU(DD, const double* p) {
  return {wasm_v128_load(p)};
}
inline void StoreU(VD a, DD, double* p) {
  wasm_v128_store(p, a.v);
}
inline VD Add(VD a, VD b) {
  return {wasm_f64x2_add(a.v, b.v)};
}
inline VD Sub(VD a, VD b) {
  return {wasm_f64x2_sub(a.v, b.v)};
}
inline VD Mul(VD a, VD b) {
  return {wasm_f64x2_mul(a.v, b.v)};
}
inline VD Div(VD a, VD b) {
  return {wasm_f64x2_div(a.v, b.v)};
}
// As Highway's float Min/Max on WASM: pmin/pmax, x86's minpd/maxpd. (f64x2.min/max propagate
// NaN and order ±0, which V8 emits as eight instructions; no NaN or order of zeros matters here.)
inline VD Min(VD a, VD b) {
  return {wasm_f64x2_pmin(b.v, a.v)};
}
inline VD Max(VD a, VD b) {
  return {wasm_f64x2_pmax(b.v, a.v)};
}
inline VD Sqrt(VD a) {
  return {wasm_f64x2_sqrt(a.v)};
}
inline VD Ceil(VD a) {
  return {wasm_f64x2_ceil(a.v)};
}
inline VD MulAdd(VD a, VD b, VD c) {
  return Add(Mul(a, b), c);
}
inline VD MulSub(VD a, VD b, VD c) {
  return Sub(Mul(a, b), c);
}
inline VD NegMulAdd(VD a, VD b, VD c) {
  return Sub(c, Mul(a, b));
}
inline MD Gt(VD a, VD b) {
  return {wasm_f64x2_gt(a.v, b.v)};
}
inline MD Eq(VD a, VD b) {
  return {wasm_f64x2_eq(a.v, b.v)};
}
inline MD And(MD a, MD b) {
  return {wasm_v128_and(a.v, b.v)};
}
inline MD AndNot(MD notA, MD b) {
  return {wasm_v128_andnot(b.v, notA.v)};
}
inline VD IfThenElse(MD m, VD yes, VD no) {
  return {wasm_v128_bitselect(yes.v, no.v, m.v)};
}
inline VD IfThenElseZero(MD m, VD yes) {
  return {wasm_v128_and(yes.v, m.v)};
}
inline VH DemoteTo(DH, VD a) {
  return {wasm_f32x4_demote_f64x2_zero(a.v)};
}
inline void StoreU(VH a, DH, float* p) {
  p[0] = wasm_f32x4_extract_lane(a.v, 0);
  p[1] = wasm_f32x4_extract_lane(a.v, 1);
}
}  // namespace dv
using DD = dv::DD;
using VD = dv::VD;
using DH = dv::DH;
#else
#error "the ray setup needs double vectors"
#endif

constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

/// The lines of a packet's rays in one volume, one ray per lane.
struct Lines {
  VF first[3], step[3];
  VF inverseStep[3];  ///< 1/step, or 0 where the ray does not move along that axis

  /// Sample positions at each lane's own sample index k.
  void at(VF k, VF p[3]) const {
    for (int a = 0; a < 3; ++a) p[a] = hn::MulAdd(k, step[a], first[a]);
  }
};

/// A packet's lines as the ray setup writes them, then loaded as vectors: lane i's samples in
/// one volume's voxel space are p(k) = first[·][i] + k·step[·][i].
struct LaneLines {
  // Not cleared: setupRays writes every lane of all three lines.
  HWY_ALIGN float first[3][kMaxLanes];
  HWY_ALIGN float step[3][kMaxLanes];

  Lines load() const {
    const DF df;
    Lines l;
    for (int a = 0; a < 3; ++a) {
      l.first[a] = hn::Load(df, first[a]);
      l.step[a] = hn::Load(df, step[a]);
      const MF moving = hn::Ne(l.step[a], hn::Zero(df));
      l.inverseStep[a] = hn::IfThenElseZero(
          moving, hn::Div(hn::Set(df, 1.0f), hn::IfThenElse(moving, l.step[a], hn::Set(df, 1.0f))));
    }
    return l;
  }
};

/// Empty-space skipping for a packet: the skip-grid byte of each lane's macrocell at positions
/// `p` (box voxel space). Cell c holds positions [c·s − 0.5, c·s + s − 0.5) per axis.
HWY_INLINE VI cellsAt(const KernelSkipGrid& skip, const VF p[3], VI cell[3],
                      VI* overlayBits = nullptr) {
  const DF df;
  const DI di;
  const VF inverse = hn::Set(df, 1.0f / static_cast<float>(skip.cellVoxels));
  for (int a = 0; a < 3; ++a) {
    // Below 0 (as far as −2²³) the integer is ≤ 0, and the clamp makes any integer a cell.
    const VF c = hn::Mul(hn::Add(p[a], hn::Set(df, 0.5f)), inverse);
    cell[a] = hn::Min(hn::Max(floorToInt(c), hn::Zero(di)), hn::Set(di, skip.cells[a] - 1));
  }
  const VI index =
      hn::Add(cell[0], hn::Mul(hn::Set(di, skip.cells[0]),
                               hn::Add(cell[1], hn::Mul(hn::Set(di, skip.cells[1]), cell[2]))));
  // 32-bit loads at byte offsets (the table has 3 bytes of padding), low byte kept.
  const auto* words = reinterpret_cast<const std::int32_t*>(skip.visible);
  const VI bits = hn::And(hn::GatherOffset(di, words, index), hn::Set(di, 0xFF));
  if (overlayBits && skip.overlayMask) {
    // The same cells' overlay bits, in the same way — only where some lane's cell has any.
    const VI marked = hn::And(bits, hn::Set(di, KernelSkipGrid::kOverlayVisible));
    *overlayBits =
        noneOf(hn::RebindMask(DF(), hn::Ne(marked, hn::Zero(di))))
            ? hn::Zero(di)
            : hn::And(hn::GatherOffset(di, reinterpret_cast<const std::int32_t*>(skip.overlayMask),
                                       index),
                      hn::Set(di, 0xFF));
  }
  return bits;
}

/// The first sample index of each lane past its cell (`cell`, from cellsAt): where the box line
/// leaves the cell, stepped back by a little so that no sample of the next cell is skipped.
HWY_INLINE VF pastCell(const KernelSkipGrid& skip, const Lines& box, const VI cell[3], VF k) {
  const DF df;
  const VF s = hn::Set(df, static_cast<float>(skip.cellVoxels));
  VF exitK = hn::Set(df, 1e30f);
  for (int a = 0; a < 3; ++a) {
    const VF c = hn::ConvertTo(df, cell[a]);
    const MF forward = hn::Gt(box.step[a], hn::Zero(df));
    const VF bound = hn::Sub(hn::Mul(hn::IfThenElse(forward, hn::Add(c, hn::Set(df, 1.0f)), c), s),
                             hn::Set(df, 0.5f));
    const VF t = hn::Mul(hn::Sub(bound, box.first[a]), box.inverseStep[a]);
    const MF moving = hn::Ne(box.step[a], hn::Zero(df));
    exitK = hn::Min(exitK, hn::IfThenElse(moving, t, hn::Set(df, 1e30f)));
  }
  const VF next = hn::Add(hn::Floor(hn::Sub(exitK, hn::Set(df, 1e-3f))), hn::Set(df, 1.0f));
  return hn::Max(hn::Add(k, hn::Set(df, 1.0f)), next);
}

/// The samples of each lane's box line that can lie in `reach` (fine cells of `skip`, one voxel
/// wider for rounding): from `first` (≥ 0) to before `end`, which it lowers; a lane whose line
/// misses the box gets end 0. Every sample left out is in an empty cell.
HWY_INLINE void keepWithin(const KernelSkipGrid& skip, const CellBox& reach, const Lines& box,
                           VF& first, VF& end) {
  const DF df;
  const float s = static_cast<float>(skip.cellVoxels);
  VF enter = hn::Zero(df), exit = hn::Set(df, 1e30f);
  MF missed = hn::FirstN(df, 0);
  for (int a = 0; a < 3; ++a) {
    // Cell c holds positions [c·s − ½, c·s + s − ½) per axis.
    const VF lo = hn::Set(df, static_cast<float>(reach[a]) * s - 1.5f);
    const VF hi = hn::Set(df, static_cast<float>(reach[a + 3] + 1) * s + 0.5f);
    const MF moving = hn::Ne(box.step[a], hn::Zero(df));
    const VF ta = hn::Mul(hn::Sub(lo, box.first[a]), box.inverseStep[a]);
    const VF tb = hn::Mul(hn::Sub(hi, box.first[a]), box.inverseStep[a]);
    enter = hn::IfThenElse(moving, hn::Max(enter, hn::Min(ta, tb)), enter);
    exit = hn::IfThenElse(moving, hn::Min(exit, hn::Max(ta, tb)), exit);
    const MF outside = hn::Or(hn::Lt(box.first[a], lo), hn::Gt(box.first[a], hi));
    missed = hn::Or(missed, hn::AndNot(moving, outside));
  }
  first = hn::Max(first, hn::Floor(enter));
  end = hn::IfThenElseZero(hn::Not(missed),
                           hn::Min(end, hn::Add(hn::Floor(exit), hn::Set(df, 2.0f))));
}

/// Ray setup of a packet (as `CameraFrame::rayThroughPixel`, `setupRay` and `sampleCount` per
/// lane, the same double-precision formulas) in double vectors: for the few samples of a
/// functional frame, setting rays up one lane at a time cost as much as marching them.
/// Writes each lane's world direction, sample count (0: no samples), first sample's distance
/// and its lines in the box, anatomy and functional volumes (a layer not drawn: the box's).
void setupRays(const KernelScene& sc, int x0, int y0, int w, int x1, int y1, LaneLines& boxL,
               LaneLines& anatL, LaneLines& funcL, float dir[3][kMaxLanes], float total[kMaxLanes],
               double tFirst[kMaxLanes], double directionWorld[3][kMaxLanes]) {
  const DD dd;
  const DH dh;
  const std::size_t lanes = hn::Lanes(DF()), wide = dv::Lanes(dd);
  const CameraFrame& camera = sc.camera;
  const RaysInVolume& inBox = sc.boxRays;
  // A volume in the box's own voxel space has the box's lines: copied below, not computed twice.
  const bool anatomyLines = sc.anatomyOn && !sc.anatomyRays.boxSpace,
             functionalLines = sc.functionalOn && !sc.functionalRays.boxSpace;
  HWY_ALIGN double pixelX[kMaxLanes], pixelY[kMaxLanes], inImage[kMaxLanes];
  for (std::size_t lane = 0; lane < lanes; ++lane) {
    const int x = x0 + static_cast<int>(lane) % w, y = y0 + static_cast<int>(lane) / w;
    pixelX[lane] = x + 0.5, pixelY[lane] = y + 0.5;  // through the pixel's centre
    inImage[lane] = x < x1 && y < y1 ? 1.0 : 0.0;
  }
  const VD one = dv::Set(dd, 1.0), zero = dv::Zero(dd);
  const VD step = dv::Set(dd, sc.stepMm), halfStep = dv::Set(dd, 0.5 * sc.stepMm);
  // d = (forward + right·ndcX + up·ndcY)·inverseLength, per axis, for one space's axes.
  const auto directionIn = [&](const RaysInVolume& rays, int a, VD ndcX, VD ndcY, VD invLength) {
    return dv::Mul(dv::MulAdd(dv::Set(dd, rays.upVoxel[a]), ndcY,
                              dv::MulAdd(dv::Set(dd, rays.rightVoxel[a]), ndcX,
                                         dv::Set(dd, rays.forwardVoxel[a]))),
                   invLength);
  };
  const auto storeLine = [&](const RaysInVolume& rays, LaneLines& out, std::size_t base, VD ndcX,
                             VD ndcY, VD invLength, VD t) {
    for (int a = 0; a < 3; ++a) {
      const VD d = directionIn(rays, a, ndcX, ndcY, invLength);
      dv::StoreU(dv::DemoteTo(dh, dv::MulAdd(d, t, dv::Set(dd, rays.originVoxel[a]))), dh,
                 out.first[a] + base);
      dv::StoreU(dv::DemoteTo(dh, dv::Mul(d, step)), dh, out.step[a] + base);
    }
  };
  for (std::size_t base = 0; base < lanes; base += wide) {
    const VD ndcX = dv::MulSub(dv::LoadU(dd, pixelX + base),
                               dv::Set(dd, 2.0 / camera.width * camera.tanHalfFovY * camera.aspect),
                               dv::Set(dd, camera.tanHalfFovY * camera.aspect));
    const VD ndcY = dv::NegMulAdd(dv::LoadU(dd, pixelY + base),
                                  dv::Set(dd, 2.0 / camera.height * camera.tanHalfFovY),
                                  dv::Set(dd, camera.tanHalfFovY));
    const VD invLength =
        dv::Div(one, dv::Sqrt(dv::MulAdd(ndcX, ndcX, dv::MulAdd(ndcY, ndcY, one))));
    const Vec3 worldAxes[3] = {camera.forwardWorld, camera.rightWorld, camera.upWorld};
    for (int a = 0; a < 3; ++a) {
      const VD d = dv::Mul(
          dv::MulAdd(dv::Set(dd, worldAxes[2][a]), ndcY,
                     dv::MulAdd(dv::Set(dd, worldAxes[1][a]), ndcX, dv::Set(dd, worldAxes[0][a]))),
          invLength);
      dv::StoreU(d, dd, directionWorld[a] + base);
      dv::StoreU(dv::DemoteTo(dh, d), dh, dir[a] + base);
    }
    // The box, slab by slab in its voxel space (as segmentInBox; an axis the ray does not move
    // along either excludes the ray or leaves t alone).
    VD t0 = zero, t1 = dv::Set(dd, std::numeric_limits<double>::infinity());
    auto hit = dv::Gt(dv::LoadU(dd, inImage + base), zero);
    for (int a = 0; a < 3; ++a) {
      const VD d = directionIn(inBox, a, ndcX, ndcY, invLength);
      const double o = inBox.originVoxel[a];
      const double lo = -0.5, hi = static_cast<double>(sc.boxGrid->dims[a]) - 0.5;
      const auto still = dv::Eq(d, zero);
      if (o < lo || o > hi) hit = dv::AndNot(still, hit);
      const VD ta = dv::Div(dv::Set(dd, lo - o), d), tb = dv::Div(dv::Set(dd, hi - o), d);
      t0 = dv::IfThenElse(still, t0, dv::Max(t0, dv::Min(ta, tb)));
      t1 = dv::IfThenElse(still, t1, dv::Min(t1, dv::Max(ta, tb)));
    }
    hit = dv::And(hit, dv::Gt(t1, t0));
    // Samples k = 0, 1, … with tEnter + (k + ½)·step < tExit; k stays an exact integer as a
    // float up to 2^24 samples.
    const VD samples =
        dv::Min(dv::Max(dv::Ceil(dv::Sub(dv::Div(dv::Sub(t1, t0), step), dv::Set(dd, 0.5))), zero),
                dv::Set(dd, double(1 << 24)));
    dv::StoreU(dv::DemoteTo(dh, dv::IfThenElseZero(hit, samples)), dh, total + base);
    const VD first = dv::Add(t0, halfStep);
    dv::StoreU(first, dd, tFirst + base);
    storeLine(inBox, boxL, base, ndcX, ndcY, invLength, first);
    if (anatomyLines) storeLine(sc.anatomyRays, anatL, base, ndcX, ndcY, invLength, first);
    if (functionalLines) storeLine(sc.functionalRays, funcL, base, ndcX, ndcY, invLength, first);
  }
  // A layer not drawn takes the box's lines too, so that every line the caller holds is set.
  if (!anatomyLines) anatL = boxL;
  if (!functionalLines) funcL = boxL;
}

/// The activity of a packet at positions `p` (functional voxel space) and where it shows, by the
/// thresholds as the kernel's loop tests them.
HWY_INLINE MF activityShowsAt(const KernelScene& sc, const VF p[3], MF here, VF& activity,
                              VF& magnitude, MF& negative, PairCache* pairs) {
  const DF df;
  MF inside;
  if (sc.difference.voxels) {
    activity = sampleTrilinear(sc.difference, p, inside, pairs, here);
  } else {
    MF insideBase;
    const VF cur = sampleTrilinear(sc.current, p, inside);
    activity = hn::Sub(cur, sampleTrilinear(sc.baseline, p, insideBase));
  }
  inside = hn::And(inside, here);
  magnitude = hn::Abs(activity);
  negative = hn::FirstN(df, 0);
  if (sc.signedActivity) {  // ±: each sign its own threshold and half of the table
    const VF zero = hn::Zero(df);
    const MF positive = hn::And(
        inside, hn::And(hn::Gt(activity, zero), hn::Ge(activity, hn::Set(df, sc.threshold))));
    negative = hn::And(inside, hn::And(hn::Lt(activity, zero),
                                       hn::Ge(magnitude, hn::Set(df, sc.negativeThreshold))));
    return hn::Or(positive, negative);
  }
  return hn::And(inside, hn::And(hn::Ge(magnitude, hn::Set(df, sc.threshold)),
                                 hn::Gt(magnitude, hn::Zero(df))));
}

/// Whether each lane's sample k is one the clip planes keep.
HWY_INLINE MF keptByClip(VF k, VF windowFirst, VF windowLast, MF keepInside) {
  const MF inWindow = hn::And(hn::Ge(k, windowFirst), hn::Le(k, windowLast));
  return hn::Or(hn::And(inWindow, keepInside), hn::AndNot(keepInside, hn::Not(inWindow)));
}

/// Show-through's first pass: each lane's first run of samples from `k` (before `end`) where
/// activity shows — the run's (with `run`) or a map layer's (overlayMapShows) — its first sample
/// into `first`, the sample past it into `past`, both −1 where none does; the activity alone
/// sampled, and only in cells that can hold it.
void firstActiveRuns(const KernelScene& sc, const Lines& box, const Lines& func, bool run, VF k,
                     VF end, bool clipped, VF windowFirst, VF windowLast, MF keepInside, VF& first,
                     VF& past) {
  const DF df;
  const DI di;
  first = past = hn::Set(df, -1.0f);
  MF searching = hn::Lt(k, end), running = hn::FirstN(df, 0);
  while (!noneOf(hn::Or(searching, running))) {
    VF next = hn::Add(k, hn::Set(df, 1.0f));
    MF here = hn::Or(searching, running);
    VF pBox[3];
    box.at(k, pBox);
    // Per lane: whether its cell can hold the run's activity, and which map layers can show.
    MF runHere = hn::FirstN(df, run ? hn::Lanes(df) : 0);
    VI mapBits = hn::Set(di, sc.overlayMapBits);
    if (sc.skip.visible) {  // a lane in a cell without activity jumps past it (or its run ends)
      VI cell[3], overlayBits = hn::Set(di, 0xFF);
      const VI bits = cellsAt(sc.skip, pBox, cell, &overlayBits);
      runHere = hn::And(
          runHere,
          hn::RebindMask(df, hn::Ne(hn::And(bits, hn::Set(di, KernelSkipGrid::kActivityVisible)),
                                    hn::Zero(di))));
      mapBits = hn::And(mapBits, overlayBits);
      here = hn::And(here, hn::Or(runHere, hn::RebindMask(df, hn::Ne(mapBits, hn::Zero(di)))));
      next = hn::IfThenElse(here, next, pastCell(sc.skip, box, cell, k));
    }
    if (clipped) here = hn::And(here, keptByClip(k, windowFirst, windowLast, keepInside));
    MF shows = hn::FirstN(df, 0);
    if (run && !noneOf(hn::And(here, runHere))) {
      VF p[3];
      func.at(k, p);
      VF activity, magnitude;
      MF negative;
      shows =
          activityShowsAt(sc, p, hn::And(here, runHere), activity, magnitude, negative, nullptr);
    }
    for (int i = 0; i < sc.overlayCount && !noneOf(hn::AndNot(shows, here)); ++i) {
      const MF on = hn::AndNot(
          shows, hn::And(here, hn::RebindMask(df, hn::Ne(hn::And(mapBits, hn::Set(di, 1 << i)),
                                                         hn::Zero(di)))));
      if (noneOf(on)) continue;
      shows = hn::Or(shows, overlayMapShowsAt(sc.overlays[static_cast<std::size_t>(i)], pBox, on));
    }
    const MF stopped = hn::AndNot(shows, running);
    past = hn::IfThenElse(stopped, k, past);
    running = hn::AndNot(stopped, running);
    const MF found = hn::And(searching, shows);
    first = hn::IfThenElse(found, k, first);
    running = hn::Or(running, found);
    searching = hn::AndNot(found, searching);
    k = next;
    searching = hn::And(searching, hn::Lt(k, end));
    const MF ranOut = hn::And(running, hn::Ge(k, end));
    past = hn::IfThenElse(ranOut, end, past);
    running = hn::AndNot(ranOut, running);
  }
}

/// Show-through's veil on a packet's anatomy samples in front of the activity (ShowThrough):
/// at a lane's first tissue sample its veil is set from the depth of its activity; each front
/// sample then keeps only what holds the ray's opacity (1 − transmit) at the veil.
HWY_INLINE void veilFront(const KernelScene& sc, VF k, VF firstActive, VF pastActive, MF sampling,
                          VF transmit, VF& veil, MF& veilSet, VF& alpha, VF& r, VF& g, VF& b) {
  const DF df;
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  const MF front = hn::And(hn::And(sampling, hn::Lt(k, pastActive)), hn::Gt(alpha, zero));
  if (noneOf(front)) return;
  const MF fresh = hn::AndNot(veilSet, front);
  if (!noneOf(fresh)) {
    const VF depth = hn::Mul(hn::Sub(firstActive, k), hn::Set(df, float(sc.stepMm)));
    const VF limit = hn::Set(df, sc.showThroughMm);
    const VF shown =
        hn::MulAdd(hn::Set(df, float(ShowThrough::kFarVeil - ShowThrough::kNearVeil)),
                   hn::Min(hn::Div(depth, limit), one), hn::Set(df, float(ShowThrough::kNearVeil)));
    veil = hn::IfThenElse(fresh, hn::IfThenElse(hn::Le(depth, limit), shown, one), veil);
    veilSet = hn::Or(veilSet, fresh);
  }
  const VF accumulated = hn::Sub(one, transmit);
  const VF allowed =
      hn::IfThenElseZero(hn::Lt(accumulated, veil), hn::Div(hn::Sub(veil, accumulated), transmit));
  const MF cut = hn::And(front, hn::Gt(alpha, allowed));
  if (noneOf(cut)) return;
  const VF keep = hn::IfThenElse(cut, hn::Div(allowed, hn::IfThenElse(cut, alpha, one)), one);
  alpha = hn::Mul(alpha, keep), r = hn::Mul(r, keep), g = hn::Mul(g, keep), b = hn::Mul(b, keep);
}

/// Writes a packet's composited colours over the background into its pixels inside [x1, y1).
void storePixels(const KernelScene& sc, VF transmit, VF accR, VF accG, VF accB, int x0, int y0,
                 int w, int x1, int y1, Frame& frame) {
  const DF df;
  HWY_ALIGN float outR[kMaxLanes], outG[kMaxLanes], outB[kMaxLanes], outT[kMaxLanes];
  hn::Store(hn::MulAdd(transmit, hn::Set(df, sc.background.r), accR), df, outR);
  hn::Store(hn::MulAdd(transmit, hn::Set(df, sc.background.g), accG), df, outG);
  hn::Store(hn::MulAdd(transmit, hn::Set(df, sc.background.b), accB), df, outB);
  hn::Store(transmit, df, outT);
  for (std::size_t lane = 0; lane < hn::Lanes(df); ++lane) {
    const int x = x0 + static_cast<int>(lane) % w, y = y0 + static_cast<int>(lane) / w;
    if (x >= x1 || y >= y1) continue;
    float* out = frame.pixel(x, y);
    out[0] = outR[lane], out[1] = outG[lane], out[2] = outB[lane], out[3] = 1.0f - outT[lane];
  }
}

/// Casts a packet of rays, one per lane: pixels x0 + (lane mod w), y0 + (lane div w), those
/// outside [x1, y1) left alone. Each lane marches, skips and terminates on its own; sampling,
/// classification and compositing are vectorized across the rays. Returns samples evaluated.
/// One loop per set of layers drawn (kAnatomy, kFunctional: sc.anatomyOn, sc.functionalOn), so
/// that a loop holds no vectors of a layer it does not draw.
template <bool kAnatomy, bool kFunctional>
std::int64_t castPacket(const KernelScene& sc, int x0, int y0, int w, int x1, int y1, Frame& frame,
                        const CellBox* reach) {
  const DF df;
  const DI di;
  const std::size_t lanes = hn::Lanes(df);

  // Ray setup in double precision (as the reference), the lanes side by side.
  LaneLines boxL, anatL, funcL;
  HWY_ALIGN float dir[3][kMaxLanes], total[kMaxLanes];  // setupRays writes every lane
  HWY_ALIGN float clipFirst[kMaxLanes] = {}, clipLast[kMaxLanes] = {};
  HWY_ALIGN std::int32_t clipKeepInside[kMaxLanes] = {};
  const bool clipped = sc.clip && !sc.clip->clipPlanes.empty();
  HWY_ALIGN double tFirst[kMaxLanes], directionWorld[3][kMaxLanes];
  setupRays(sc, x0, y0, w, x1, y1, boxL, anatL, funcL, dir, total, tFirst, directionWorld);
  if (clipped)
    for (std::size_t lane = 0; lane < lanes; ++lane) {
      if (!(total[lane] > 0)) continue;
      const Vec3 d{directionWorld[0][lane], directionWorld[1][lane], directionWorld[2][lane]};
      const auto samples = static_cast<std::int64_t>(total[lane]);
      const SampleWindow clip =
          clipSamples(*sc.clip, Ray{sc.camera.eyeWorld, d}, tFirst[lane], sc.stepMm);
      // As floats the window's ends must stay exact integers: clamp them to the ray's samples.
      clipFirst[lane] = static_cast<float>(std::clamp<std::int64_t>(clip.first, -1, samples));
      clipLast[lane] = static_cast<float>(std::clamp<std::int64_t>(clip.last, -1, samples));
      clipKeepInside[lane] = clip.keepInside ? -1 : 0;
    }
  const Lines box = boxL.load(), anat = anatL.load(), func = funcL.load();
  VF end = hn::Load(df, total), k = hn::Zero(df);
  if (reach) keepWithin(sc.skip, *reach, box, k, end);
  VF direction[3];
  for (int a = 0; a < 3; ++a) direction[a] = hn::Load(df, dir[a]);
  const VF windowFirst = hn::Load(df, clipFirst), windowLast = hn::Load(df, clipLast);
  const MF keepInside = hn::RebindMask(df, hn::Ne(hn::Load(di, clipKeepInside), hn::Zero(di)));

  const VF one = hn::Set(df, 1.0f);
  VF transmit = one;
  VF accR = hn::Zero(df), accG = hn::Zero(df), accB = hn::Zero(df);
  MF live = hn::Lt(k, end);  // lanes with samples left that have not yet turned opaque
  const VF terminateTransmit = hn::Set(df, 1.0f - sc.terminateAt);
  std::int64_t evaluated = 0;
  // Where every live lane is in a cell with kSameAround, the next `sameRun` samples of each stay
  // among that cell's neighbours (they move less than a cell along every axis) and keep its
  // bits: the packet takes them without looking at the skip grid.
  int sameRun = 0, unlooked = 0;
  if (sc.skip.visible) {
    VF largest = hn::Zero(df);
    for (int a = 0; a < 3; ++a) largest = hn::Max(largest, hn::Abs(box.step[a]));
    const float step = hn::GetLane(hn::MaxOfLanes(df, largest));
    const float s = static_cast<float>(sc.skip.cellVoxels) - 0.01f;  // margin for rounding
    if (step > 0) sameRun = static_cast<int>(std::min(s / step, 1e6f));
  }
  // Show-through: each lane's first sample of activity (the run's or a map layer's), found
  // before the march.
  const bool showThrough = kAnatomy && sc.showThroughMm > 0;
  VF firstActive = hn::Set(df, -1.0f), pastActive = firstActive;
  if (showThrough)
    firstActiveRuns(sc, box, func, kFunctional, k, end, clipped, windowFirst, windowLast,
                    keepInside, firstActive, pastActive);
  VF veil = one;
  MF veilSet = hn::FirstN(df, 0);
  VI bits = hn::Zero(di);
  // Per lane, which overlays can show in its cell (all of them without an overlay mask).
  VI overlayBits = hn::Set(di, 0xFF);
  // Each lane's first sample past the cell it was last looked up in: before it, the lane is
  // still in that cell, with its bits, so the grid need not be read until some live lane
  // reaches it.
  VF lookAgain = hn::Zero(df);
  PairCache differencePairs;
  // One per layer; none (and no work) in a scene without layers.
  std::vector<PairCache> overlayPairs(static_cast<std::size_t>(sc.overlayCount));
  while (!noneOf(live)) {
    // The next sample of every lane follows from k and the skip grid alone, never from what was
    // sampled: the march runs ahead of the gathers, so their latencies overlap across steps.
    VF kNext = hn::Add(k, one);
    MF sampling = live;
    MF activityHere = live, anatomyHere = live;
    if (sc.skip.visible && unlooked > 0) {
      --unlooked;
    } else if (sc.skip.visible && !noneOf(hn::And(live, hn::Ge(k, lookAgain)))) {
      VF pBox[3];
      box.at(k, pBox);
      VI cell[3];
      bits = cellsAt(sc.skip, pBox, cell, &overlayBits);
      const MF empty = hn::RebindMask(df, hn::Eq(bits, hn::Zero(di)));
      const MF same = hn::RebindMask(
          df, hn::Ne(hn::And(bits, hn::Set(di, KernelSkipGrid::kSameAround)), hn::Zero(di)));
      if (noneOf(hn::AndNot(same, live))) unlooked = sameRun;
      lookAgain = pastCell(sc.skip, box, cell, k);
      if (!noneOf(hn::And(empty, live))) {  // they jump past their cell, sample nothing
        VF jump = lookAgain;
        if (sc.skip.coarse) {  // or past the whole coarse cell, where that is empty too
          VI coarseCell[3];
          const VI coarseBits = cellsAt(*sc.skip.coarse, pBox, coarseCell);
          const MF far = hn::And(empty, hn::RebindMask(df, hn::Eq(coarseBits, hn::Zero(di))));
          if (!noneOf(far))
            jump = hn::IfThenElse(far, hn::Max(jump, pastCell(*sc.skip.coarse, box, coarseCell, k)),
                                  jump);
        }
        kNext = hn::IfThenElse(empty, jump, kNext);
        sampling = hn::AndNot(empty, live);
      }
    }
    if (sc.skip.activityMarked) {  // combined: each layer only where its bit says it shows
      activityHere = hn::RebindMask(
          df, hn::Ne(hn::And(bits, hn::Set(di, KernelSkipGrid::kActivityVisible)), hn::Zero(di)));
      anatomyHere = hn::RebindMask(
          df, hn::Ne(hn::And(bits, hn::Set(di, KernelSkipGrid::kAnatomyVisible)), hn::Zero(di)));
    }
    if (noneOf(sampling)) {
      k = kNext;
      live = hn::And(live, hn::Lt(k, end));
      continue;
    }
    VF alpha = hn::Zero(df), r = hn::Zero(df), g = hn::Zero(df), b = hn::Zero(df);
    if (kAnatomy && !noneOf(hn::And(sampling, anatomyHere))) {
      VF p[3];
      anat.at(k, p);
      MF inside;
      const VF v = sampleTrilinear(sc.anatomy, p, inside);
      const MF on = hn::And(
          hn::And(sampling, inside),
          hn::And(hn::Ge(v, hn::Set(df, sc.windowMin)), hn::Le(v, hn::Set(df, sc.windowMax))));
      const VF position =
          hn::Mul(hn::Sub(v, hn::Set(df, sc.windowMin)), hn::Set(df, sc.windowToLut));
      if (sc.shading && !noneOf(on)) {
        VF sr = hn::Zero(df), sg = hn::Zero(df), sb = hn::Zero(df);
        addFromLut(*sc.anatomyLut, position, on, alpha, sr, sg, sb, hn::FirstN(df, 0));
        const VF f = shadeFactors(sc, p, direction);
        r = hn::MulAdd(sr, f, r);
        g = hn::MulAdd(sg, f, g);
        b = hn::MulAdd(sb, f, b);
      } else if (!noneOf(on)) {  // a packet wholly outside the window adds nothing
        addFromLut(*sc.anatomyLut, position, on, alpha, r, g, b, hn::FirstN(df, 0));
      }
      if (showThrough)
        veilFront(sc, k, firstActive, pastActive, sampling, transmit, veil, veilSet, alpha, r, g,
                  b);
    }
    const MF functionalHere = hn::And(sampling, activityHere);
    if (kFunctional && !noneOf(functionalHere)) {
      VF p[3];
      func.at(k, p);
      VF activity, magnitude;
      MF negative;
      const MF on =
          activityShowsAt(sc, p, functionalHere, activity, magnitude, negative, &differencePairs);
      const VF position = hn::Min(hn::Mul(magnitude, hn::Set(df, sc.magnitudeToLut)),
                                  hn::Set(df, float(kLutEntries - 1)));
      if (noneOf(on)) {  // no lane above its threshold: nothing to classify
      } else if (sc.opacityMap.voxels) {
        addDualCoded(sc, p, magnitude, position, on, negative, alpha, r, g, b);
      } else {
        addFromLut(*sc.functionalLut, position, on, alpha, r, g, b, negative);
      }
    }
    if (sc.overlayCount > 0) {  // each overlay in turn over what is below (Scene's order)
      MF here = sampling;
      if (sc.skip.overlayMask)
        here = hn::And(here, hn::RebindMask(df, hn::Ne(overlayBits, hn::Zero(di))));
      if (!noneOf(here)) {
        VF pBox[3];
        box.at(k, pBox);
        for (int i = 0; i < sc.overlayCount; ++i) {
          const MF on = hn::And(
              here,
              hn::RebindMask(df, hn::Ne(hn::And(overlayBits, hn::Set(di, 1 << i)), hn::Zero(di))));
          if (noneOf(on)) continue;
          VF la, lr, lg, lb;
          overlaySample(sc.overlays[static_cast<std::size_t>(i)], pBox, on, la, lr, lg, lb,
                        &overlayPairs[static_cast<std::size_t>(i)]);
          blendOverlay(sc.overlays[static_cast<std::size_t>(i)].blend, la, lr, lg, lb, alpha, r, g,
                       b);
        }
      }
    }
    if (clipped) {  // the samples the clip planes remove add nothing
      const MF kept = keptByClip(k, windowFirst, windowLast, keepInside);
      alpha = hn::IfThenElseZero(kept, alpha);
      r = hn::IfThenElseZero(kept, r);
      g = hn::IfThenElseZero(kept, g);
      b = hn::IfThenElseZero(kept, b);
    }
    evaluated += static_cast<std::int64_t>(countOf(sampling));
    // Front to back (paper, eq. 1–2): C += T·c, T ·= 1 − α; lanes that did not sample add 0.
    accR = hn::MulAdd(transmit, r, accR);
    accG = hn::MulAdd(transmit, g, accG);
    accB = hn::MulAdd(transmit, b, accB);
    transmit = hn::Mul(transmit, hn::Sub(one, hn::Min(alpha, one)));
    // Early termination, per lane, right after the sample that reached terminateAt.
    const MF opaque = hn::And(sampling, hn::Le(transmit, terminateTransmit));
    live = hn::AndNot(opaque, hn::And(live, hn::Lt(kNext, end)));
    k = kNext;
  }

  storePixels(sc, transmit, accR, accG, accB, x0, y0, w, x1, y1, frame);
  return evaluated;
}

/// The ceiling of `castPacket` (KernelScene::ceiling): the same packet, ray setup, bricked
/// sampling, classification and compositing, but every lane takes every sample of its ray in the
/// box: no skipping, no early termination, no clip planes, no per-layer cell bits. What the real
/// kernel loses to divergence and to the work of skipping shows as the gap between the two.
std::int64_t castPacketCeiling(const KernelScene& sc, int x0, int y0, int w, int x1, int y1,
                               Frame& frame) {
  const DF df;
  LaneLines boxL, anatL, funcL;
  HWY_ALIGN float dir[3][kMaxLanes], total[kMaxLanes];  // setupRays writes every lane
  HWY_ALIGN double tFirst[kMaxLanes], directionWorld[3][kMaxLanes];
  setupRays(sc, x0, y0, w, x1, y1, boxL, anatL, funcL, dir, total, tFirst, directionWorld);
  const Lines anat = anatL.load(), func = funcL.load();
  const VF end = hn::Load(df, total);
  const VF one = hn::Set(df, 1.0f);
  VF k = hn::Zero(df), transmit = one;
  VF accR = hn::Zero(df), accG = hn::Zero(df), accB = hn::Zero(df);
  std::int64_t evaluated = 0;
  for (MF live = hn::Lt(k, end); !noneOf(live); live = hn::Lt(k, end)) {
    VF alpha = hn::Zero(df), r = hn::Zero(df), g = hn::Zero(df), b = hn::Zero(df);
    if (sc.anatomyOn) {
      VF p[3];
      anat.at(k, p);
      MF inside;
      const VF v = sampleTrilinear(sc.anatomy, p, inside);
      const MF on = hn::And(hn::And(live, inside), hn::And(hn::Ge(v, hn::Set(df, sc.windowMin)),
                                                           hn::Le(v, hn::Set(df, sc.windowMax))));
      addFromLut(*sc.anatomyLut,
                 hn::Mul(hn::Sub(v, hn::Set(df, sc.windowMin)), hn::Set(df, sc.windowToLut)), on,
                 alpha, r, g, b, hn::FirstN(df, 0));
    }
    if (sc.functionalOn && sc.difference.voxels) {
      VF p[3];
      func.at(k, p);
      MF inside;
      const VF magnitude = hn::Abs(sampleTrilinear(sc.difference, p, inside));
      const MF on = hn::And(hn::And(live, inside), hn::Ge(magnitude, hn::Set(df, sc.threshold)));
      addFromLut(*sc.functionalLut,
                 hn::Min(hn::Mul(magnitude, hn::Set(df, sc.magnitudeToLut)),
                         hn::Set(df, float(kLutEntries - 1))),
                 on, alpha, r, g, b, hn::FirstN(df, 0));
    }
    evaluated += static_cast<std::int64_t>(countOf(live));
    accR = hn::MulAdd(transmit, r, accR);
    accG = hn::MulAdd(transmit, g, accG);
    accB = hn::MulAdd(transmit, b, accB);
    transmit = hn::Mul(transmit, hn::Sub(one, hn::Min(alpha, one)));
    k = hn::Add(k, one);
  }
  storePixels(sc, transmit, accR, accG, accB, x0, y0, w, x1, y1, frame);
  return evaluated;
}

void RenderTileImpl(const KernelScene& sc, int x0, int y0, int x1, int y1, Frame& frame,
                    const CellBox* reach) {
  // Packets of nearby pixels (4×4 for 16 lanes, 4×2 for 8, 2×2 for 4), so that their rays
  // enter, cross and leave the tissue nearly together.
  const int lanes = static_cast<int>(hn::Lanes(DF()));
  int w = 1;
  while (w * w < lanes) w *= 2;
  const int h = lanes / w;
  const auto cast = sc.ceiling                        ? nullptr
                    : sc.anatomyOn && sc.functionalOn ? &castPacket<true, true>
                    : sc.anatomyOn                    ? &castPacket<true, false>
                    : sc.functionalOn                 ? &castPacket<false, true>
                                                      : &castPacket<false, false>;
  std::int64_t samples = 0;
  for (int y = y0; y < y1; y += h)
    for (int x = x0; x < x1; x += w)
      samples += cast ? cast(sc, x, y, w, x1, y1, frame, reach)
                      : castPacketCeiling(sc, x, y, w, x1, y1, frame);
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

bool gathersReach(const KernelVolume& v) {
  std::int64_t elements = std::int64_t{v.dims[0]} * v.dims[1] * v.dims[2];
  constexpr int B = BrickedVolume::kBrick;
  if (v.bricked)
    elements = std::int64_t{v.bricks[0]} * v.bricks[1] * ((v.dims[2] + B - 1) / B) *
               BrickedVolume::kBrickValues;
  return (v.compact ? 2 * elements : elements) < (std::int64_t{1} << 31);
}

void renderTile(const KernelScene& scene, int x0, int y0, int x1, int y1, Frame& frame,
                const CellBox* reach) {
  HWY_DYNAMIC_DISPATCH(RenderTileImpl)(scene, x0, y0, x1, y1, frame, reach);
}

const char* simdTargetName() {
  return HWY_DYNAMIC_DISPATCH(TargetNameImpl)();
}

}  // namespace boldray::cpu
#endif
