// The fast kernel's sampling and classification of a packet (part of fast_kernel.cpp, compiled
// once per SIMD target with it): trilinear samples of a volume in either layout, table lookups,
// dual coding and gradient shading. Per-target include guard, as Highway's own -inl.h headers.
#if defined(BOLDRAY_BACKENDS_CPU_KERNEL_SAMPLING_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef BOLDRAY_BACKENDS_CPU_KERNEL_SAMPLING_INL_H_
#undef BOLDRAY_BACKENDS_CPU_KERNEL_SAMPLING_INL_H_
#else
#define BOLDRAY_BACKENDS_CPU_KERNEL_SAMPLING_INL_H_
#endif

// clang-format off
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
// clang-format on

#include <algorithm>
#include <bit>
#include <cstdint>

#include "boldray/backends/cpu/fast_kernel.h"
#include "boldray/volume/bricked_volume.h"

HWY_BEFORE_NAMESPACE();
namespace boldray::cpu::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;

/// hn::AllFalse and hn::CountTrue of a packet's mask. Highway 1.0.3's WebAssembly targets move
/// each 64-bit half of a mask to a scalar register to test it (for 8 lanes, 4 extracts and 3
/// ORs on x64) or store it to count it; v128.any_true is one vector test and i32x4.bitmask one
/// move mask. The packet loop tests masks about 8 times a step.
HWY_INLINE bool noneOf(MF m) {
#if HWY_TARGET == HWY_WASM_EMU256
  return !wasm_v128_any_true(wasm_v128_or(m.m0.raw, m.m1.raw));
#elif HWY_TARGET == HWY_WASM
  return !wasm_v128_any_true(m.raw);
#else
  return hn::AllFalse(DF(), m);
#endif
}

HWY_INLINE std::size_t countOf(MF m) {
#if HWY_TARGET == HWY_WASM_EMU256
  return static_cast<std::size_t>(std::popcount(wasm_i32x4_bitmask(m.m0.raw)) +
                                  std::popcount(wasm_i32x4_bitmask(m.m1.raw)));
#elif HWY_TARGET == HWY_WASM
  return static_cast<std::size_t>(std::popcount(wasm_i32x4_bitmask(m.raw)));
#else
  return hn::CountTrue(DF(), m);
#endif
}

/// Highway's WebAssembly targets. V8 makes i32x4.trunc_sat_f32x4_s about 7 instructions, so
/// there the conversions below go through the float's bits instead.
constexpr bool kWasm = HWY_TARGET == HWY_WASM_EMU256 || HWY_TARGET == HWY_WASM;

/// The integer a float holds once `magic` is added (2²³ for a whole number in [0, 2²³), 1.5·2²³
/// to round either sign): it sits in the low mantissa bits.
HWY_INLINE VI throughMantissa(VF x, float magic) {
  const VF m = hn::Set(DF(), magic);
  return hn::Sub(hn::BitCast(DI(), hn::Add(x, m)), hn::BitCast(DI(), m));
}

/// ⌊x⌋ as an int32, for x in [0, 2²³) (truncation, x being ≥ 0; ≤ 0 for x in (−2²³, 0)); some
/// integer elsewhere.
HWY_INLINE VI floorToInt(VF x) {
  return kWasm ? throughMantissa(hn::Floor(x), 8388608.0f) : hn::ConvertTo(DI(), x);
}

/// x rounded to the nearest integer (ties to even) for |x| < 2²²; some integer elsewhere.
HWY_INLINE VI nearestToInt(VF x) {
  return kWasm ? throughMantissa(x, 12582912.0f) : hn::NearestInt(x);
}

#if HWY_TARGET != HWY_SCALAR && HWY_HAVE_INTEGER64
/// Float voxels `element` and `element` + 1 of each lane, in one 64-bit load per lane: half the
/// loads of two 32-bit gathers (a WebAssembly gather is a scalar load per lane; an x86 gather
/// costs about one per lane too).
HWY_INLINE void voxelPairs(const float* voxels, VI element, VF& low, VF& high) {
  const DF df;
  const hn::Repartition<std::int64_t, DF> d64;
  const hn::Half<DI> half;
  const auto* words = reinterpret_cast<const std::int64_t*>(voxels);
  const auto lowerLanes = hn::BitCast(
      df, hn::GatherOffset(d64, words,
                           hn::ShiftLeft<2>(hn::PromoteTo(d64, hn::LowerHalf(half, element)))));
  const auto upperLanes = hn::BitCast(
      df, hn::GatherOffset(d64, words,
                           hn::ShiftLeft<2>(hn::PromoteTo(d64, hn::UpperHalf(half, element)))));
  low = hn::ConcatEven(df, upperLanes, lowerLanes);
  high = hn::ConcatOdd(df, upperLanes, lowerLanes);
}
#endif

/// A packet's last x-pairs of one linear float volume, by each lane's first element (-1: none).
/// A functional voxel is several samples deep (dataset 1's run: 4–5 at step 1), so a packet
/// whose sampling lanes all start where they did takes the same voxels again: from here,
/// instead of a load per lane and pair.
struct PairCache {
  static constexpr std::size_t kLanes = HWY_MAX_BYTES / sizeof(float);
  HWY_ALIGN std::int32_t first[kLanes];
  HWY_ALIGN float low[4][kLanes], high[4][kLanes];
  PairCache() { std::fill(first, first + kLanes, -1); }
};

/// Trilinear samples at voxel positions `p`; `inside` is false outside the voxel box. With
/// `lastPairs` (a linear float volume's), the lanes of `needed` may take the voxels of the last
/// sample where they start at the same element; the values of lanes outside `needed` are then
/// some voxel's, not theirs.
HWY_INLINE VF sampleTrilinear(const KernelVolume& vol, const VF p[3], MF& inside,
                              [[maybe_unused]] PairCache* lastPairs = nullptr,
                              [[maybe_unused]] MF needed = MF()) {
  const DF df;
  const DI di;
  VF frac[3];
  VI index[3];
  inside = hn::FirstN(df, hn::Lanes(df));
  for (int a = 0; a < 3; ++a) {
    const float last = static_cast<float>(vol.dims[a] - 1);
    if (!vol.fillsBox)
      inside = hn::And(inside, hn::And(hn::Ge(p[a], hn::Set(df, -0.5f)),
                                       hn::Le(p[a], hn::Set(df, last + 0.5f))));
    // Clamped first: every lane reads inside the volume, whatever its position (or NaN). Not
    // negative, so truncation is the floor.
    const VF clamped = hn::Min(hn::Max(p[a], hn::Zero(df)), hn::Set(df, last));
    index[a] = floorToInt(clamped);
    frac[a] = hn::Sub(clamped, hn::ConvertTo(df, index[a]));
  }
  const float* v = vol.voxels;
  VI base, dx, dy, dz;
  if (vol.bricked) {
    // Brick (i >> log2 B), place in brick (i & (B − 1)); the apron holds every +1 neighbour.
    constexpr int B = BrickedVolume::kBrick, S = BrickedVolume::kStored;
    constexpr int kShift = std::countr_zero(static_cast<unsigned>(B));
    static_assert(B == 1 << kShift, "bricks of a power-of-two edge");
    const VI inBrick = hn::Set(di, B - 1);
    const VI brick = hn::Add(
        hn::ShiftRight<kShift>(index[0]),
        hn::Mul(hn::Set(di, vol.bricks[0]),
                hn::Add(hn::ShiftRight<kShift>(index[1]),
                        hn::Mul(hn::Set(di, vol.bricks[1]), hn::ShiftRight<kShift>(index[2])))));
    const VI local = hn::Add(hn::And(index[0], inBrick),
                             hn::Add(hn::Mul(hn::And(index[1], inBrick), hn::Set(di, S)),
                                     hn::Mul(hn::And(index[2], inBrick), hn::Set(di, S * S))));
    base = hn::Add(hn::Mul(brick, hn::Set(di, BrickedVolume::kBrickValues)), local);
    dx = hn::Set(di, 1);
    dy = hn::Set(di, S);
    dz = hn::Set(di, S * S);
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
  if (vol.compact) {
    // One 32-bit gather at a voxel's byte offset brings the voxel (low half on little-endian
    // machines) and its +x neighbour (high half), which the apron keeps in the same brick.
    static_assert(std::endian::native == std::endian::little, "int16 pairs assume little-endian");
    const auto* pairs = reinterpret_cast<const std::int32_t*>(vol.compact);
    const VI offset = hn::ShiftLeft<1>(base);
    auto pairLerp = [&](int elementDelta) {
      const VI pair = hn::GatherOffset(di, pairs, hn::Add(offset, hn::Set(di, 2 * elementDelta)));
      const VF low = hn::ConvertTo(df, hn::ShiftRight<16>(hn::ShiftLeft<16>(pair)));
      const VF high = hn::ConvertTo(df, hn::ShiftRight<16>(pair));
      return lerp(low, high, frac[0]);
    };
    constexpr int S = BrickedVolume::kStored;
    const VF c00 = pairLerp(0), c10 = pairLerp(S), c01 = pairLerp(S * S), c11 = pairLerp(S + S * S);
    return hn::Add(lerp(lerp(c00, c10, frac[1]), lerp(c01, c11, frac[1]), frac[2]),
                   hn::Set(df, vol.compactOffset));
  }
#if HWY_TARGET != HWY_SCALAR && HWY_HAVE_INTEGER64
  if (vol.dims[0] >= 2) {
    // Each x pair in one load. At the last x voxel (dx 0: clamp to edge) the pair starts one
    // voxel back and its high half is both corners, so no lane reads past its row.
    const MF lastX = hn::RebindMask(df, hn::Eq(dx, hn::Zero(di)));
    const VI first = hn::Sub(base, hn::IfThenElseZero(hn::RebindMask(di, lastX), hn::Set(di, 1)));
    // The four pairs are a function of `first` alone (its row gives dy and dz).
    const bool again =
        lastPairs &&
        noneOf(
            hn::AndNot(hn::RebindMask(df, hn::Eq(first, hn::Load(di, lastPairs->first))), needed));
    if (lastPairs && !again) hn::Store(first, di, lastPairs->first);
    auto pairLerp = [&](int j, VI start) {
      VF low, high;
      if (again) {
        low = hn::Load(df, lastPairs->low[j]), high = hn::Load(df, lastPairs->high[j]);
      } else {
        voxelPairs(v, start, low, high);
        if (lastPairs)
          hn::Store(low, df, lastPairs->low[j]), hn::Store(high, df, lastPairs->high[j]);
      }
      return lerp(hn::IfThenElse(lastX, high, low), high, frac[0]);
    };
    const VF c00 = pairLerp(0, first), c10 = pairLerp(1, hn::Add(first, dy));
    const VF c01 = pairLerp(2, hn::Add(first, dz)),
             c11 = pairLerp(3, hn::Add(first, hn::Add(dy, dz)));
    return lerp(lerp(c00, c10, frac[1]), lerp(c01, c11, frac[1]), frac[2]);
  }
#endif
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

/// Classify + colour for a packet: adds the layer's opacity and weighted colour where `on`,
/// from the table's second half where `secondHalf`.
HWY_INLINE void addFromLut(const KernelLut& lut, VF position, MF on, VF& alpha, VF& r, VF& g, VF& b,
                           MF secondHalf) {
  const DF df;
  const DI di;
  const VI index =
      hn::Add(hn::Min(hn::Max(nearestToInt(position), hn::Zero(di)), hn::Set(di, kLutEntries - 1)),
              hn::IfThenElseZero(hn::RebindMask(di, secondHalf), hn::Set(di, kLutEntries)));
  const hn::RebindToUnsigned<DF> du;
  const auto* words = reinterpret_cast<const std::int32_t*>(lut.words.data());
  const VI pair = hn::Add(index, index);
  const VI alphaRed = hn::GatherIndex(di, words, pair);
  const VI low16 = hn::Set(di, 0xFFFF);
  auto part = [&](VI halves, bool high, int channel) {
    const VI q = high ? hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, halves)))
                      : hn::And(halves, low16);
    return hn::IfThenElseZero(on, hn::Mul(hn::ConvertTo(df, q), hn::Set(df, lut.scale[channel])));
  };
  alpha = hn::Add(alpha, part(alphaRed, false, 0));
  const VF red = part(alphaRed, true, 1);
  r = hn::Add(r, red);
  if (lut.gray) {  // green and blue are red, bit for bit
    g = hn::Add(g, red);
    b = hn::Add(b, red);
    return;
  }
  const VI greenBlue = hn::GatherIndex(di, words + 1, pair);
  g = hn::Add(g, part(greenBlue, false, 2));
  b = hn::Add(b, part(greenBlue, true, 3));
}

/// Positions `p` through the rows of an affine map (3×4, row-major) into `q`.
HWY_INLINE void affineAt(const float (&m)[3][4], const VF p[3], VF q[3]) {
  const DF df;
  for (int i = 0; i < 3; ++i)
    q[i] = hn::MulAdd(hn::Set(df, m[i][0]), p[0],
                      hn::MulAdd(hn::Set(df, m[i][1]), p[1],
                                 hn::MulAdd(hn::Set(df, m[i][2]), p[2], hn::Set(df, m[i][3]))));
}

/// Dual coding (as `classifyActivity` with an opacity map): colour from the activity's table
/// position, opacity from the opacity map sampled at the same points, ramped, faded below a
/// transparent threshold, corrected for the step; added where `on`.
HWY_INLINE void addDualCoded(const KernelScene& sc, const VF p[3], VF magnitude, VF position, MF on,
                             MF negative, VF& alpha, VF& r, VF& g, VF& b) {
  const DF df;
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  VF q[3];
  affineAt(sc.opacityFromFunctional, p, q);
  MF inside;
  const VF value = sampleTrilinear(sc.opacityMap, q, inside);
  on = hn::And(on, hn::And(inside, hn::Eq(value, value)));  // NaN: no data, nothing shows
  if (noneOf(on)) return;
  VF weight =
      hn::Mul(hn::Sub(hn::Abs(value), hn::Set(df, sc.opacityLow)), hn::Set(df, sc.opacityInvRange));
  weight = hn::Min(hn::Max(weight, zero), one);
  if (sc.fadeFloor < 1) {  // thresholdFade at min(|a|, maxMagnitude), each sign its threshold
    const VF threshold = hn::IfThenElse(negative, hn::Set(df, sc.fadeNegativeThreshold),
                                        hn::Set(df, sc.fadeThreshold));
    const VF low = hn::Mul(threshold, hn::Set(df, sc.fadeFloor));
    const VF shown = hn::Min(magnitude, hn::Set(df, sc.maxMagnitude));
    VF t = hn::Div(hn::Sub(shown, low), hn::Sub(threshold, low));
    t = hn::Min(hn::Max(t, zero), one);
    const VF smooth =
        hn::Mul(hn::Mul(t, t), hn::NegMulAdd(hn::Set(df, 2.0f), t, hn::Set(df, 3.0f)));
    weight = hn::Mul(weight, hn::IfThenElse(hn::Ge(shown, threshold), one, smooth));
  }
  VF a = hn::Min(hn::Mul(weight, hn::Set(df, sc.opacityScale)), one);
  if (sc.stepRatio != 1)  // α' = 1 − (1 − α)^ratio
    a = hn::Sub(one, hn::Exp(df, hn::Mul(hn::Set(df, sc.stepRatio), hn::Log1p(df, hn::Neg(a)))));
  a = hn::IfThenElseZero(on, a);
  VF unused = zero, cr = zero, cg = zero, cb = zero;
  addFromLut(*sc.colourLut, position, on, unused, cr, cg, cb, negative);
  alpha = hn::Add(alpha, a);
  r = hn::MulAdd(a, cr, r);
  g = hn::MulAdd(a, cg, g);
  b = hn::MulAdd(a, cb, b);
}

/// Where a map layer shows (overlayMapShows) among the lanes `on`, at positions `q` of its own
/// voxel space: its value there (`value`, `negative` where it shows by the negative threshold).
/// Only the lanes in a cell of the map where it can show are sampled (the cell's byte, as
/// cellsAt reads the skip grid's: the marching cells are coarser, and turned). `pairs`: the
/// layer's voxel pairs kept from the packet's last sample of it (a map on a coarse grid is taken
/// from the same voxels for several steps, as the run's activity is).
HWY_INLINE MF mapShowsAt(const KernelOverlay& o, const VF q[3], MF on, PairCache* pairs, VF& value,
                         MF& negative) {
  const DF df;
  const DI di;
  negative = hn::FirstN(df, 0);
  value = hn::Zero(df);
  if (o.cellShows) {
    const VF inverse = hn::Set(df, o.inverseCellVoxels);
    VI cell[3];
    for (int i = 0; i < 3; ++i)
      cell[i] = hn::Min(
          hn::Max(floorToInt(hn::Mul(hn::Add(q[i], hn::Set(df, 0.5f)), inverse)), hn::Zero(di)),
          hn::Set(di, o.cellDims[i] - 1));
    const VI index =
        hn::Add(cell[0], hn::Mul(hn::Set(di, o.cellDims[0]),
                                 hn::Add(cell[1], hn::Mul(hn::Set(di, o.cellDims[1]), cell[2]))));
    const auto* words = reinterpret_cast<const std::int32_t*>(o.cellShows);
    const VI can = hn::And(hn::GatherOffset(di, words, index), hn::Set(di, 0xFF));
    on = hn::And(on, hn::RebindMask(df, hn::Ne(can, hn::Zero(di))));
    if (noneOf(on)) return on;
  }
  MF inside;
  value = sampleTrilinear(o.volume, q, inside, pairs, on);
  const VF magnitude = hn::Abs(value);
  inside = hn::And(inside, on);
  if (!o.signedValues)
    return hn::And(inside, hn::And(hn::Ge(magnitude, hn::Set(df, o.threshold)),
                                   hn::Gt(magnitude, hn::Zero(df))));
  const VF zero = hn::Zero(df);
  const MF positive = hn::And(hn::Gt(value, zero), hn::Ge(value, hn::Set(df, o.threshold)));
  negative = hn::And(
      inside, hn::And(hn::Lt(value, zero), hn::Ge(magnitude, hn::Set(df, o.negativeThreshold))));
  return hn::Or(hn::And(inside, positive), negative);
}

/// The lanes of `on` where map layer `o` shows at box positions `pBox` (show-through's test).
HWY_INLINE MF overlayMapShowsAt(const KernelOverlay& o, const VF pBox[3], MF on) {
  VF q[3], value;
  MF negative;
  affineAt(o.fromBox, pBox, q);
  return mapShowsAt(o, q, on, nullptr, value, negative);
}

/// One overlay layer's sample (as `classifyOverlay`, the table holding the step correction):
/// its opacity and weighted colour where `on`, 0 elsewhere. `pBox`: positions in the box's voxel
/// space.
HWY_INLINE void overlaySample(const KernelOverlay& o, const VF pBox[3], MF on, VF& a, VF& r, VF& g,
                              VF& b, PairCache* pairs) {
  const DF df;
  const DI di;
  VF q[3];
  affineAt(o.fromBox, pBox, q);
  a = r = g = b = hn::Zero(df);
  if (o.lut) {
    VF value;
    MF negative;
    const MF shows = mapShowsAt(o, q, on, pairs, value, negative);
    if (noneOf(shows)) return;
    const VF position = hn::Min(hn::Mul(hn::Abs(value), hn::Set(df, o.magnitudeToLut)),
                                hn::Set(df, float(kLutEntries - 1)));
    addFromLut(*o.lut, position, shows, a, r, g, b, negative);
    return;
  }
  // Labels: the nearest voxel (as `labelIndexAt`: ⌊q + ½⌋ inside the lattice).
  MF inside = on;
  VI index[3];
  for (int i = 0; i < 3; ++i) {
    const VF shifted = hn::Add(q[i], hn::Set(df, 0.5f));
    inside = hn::And(inside, hn::And(hn::Ge(shifted, hn::Zero(df)),
                                     hn::Lt(shifted, hn::Set(df, float(o.volume.dims[i])))));
    // Clamped first, so that every lane reads inside the volume; not negative, so truncation
    // is the floor.
    index[i] = floorToInt(
        hn::Min(hn::Max(shifted, hn::Zero(df)), hn::Set(df, float(o.volume.dims[i] - 1))));
  }
  if (noneOf(inside)) return;
  const VI voxel = hn::Add(
      index[0], hn::Mul(hn::Set(di, o.volume.dims[0]),
                        hn::Add(index[1], hn::Mul(hn::Set(di, o.volume.dims[1]), index[2]))));
  const VI label =
      hn::Min(hn::Max(hn::ConvertTo(di, hn::GatherIndex(df, o.volume.voxels, voxel)), hn::Zero(di)),
              hn::Set(di, o.labelEntries - 1));
  const MF shows = hn::And(inside, hn::RebindMask(df, hn::Gt(label, hn::Zero(di))));
  if (noneOf(shows)) return;
  const VI entry = hn::ShiftLeft<2>(label);
  a = hn::IfThenElseZero(shows, hn::GatherIndex(df, o.labelTable, entry));
  r = hn::IfThenElseZero(shows, hn::GatherIndex(df, o.labelTable, hn::Add(entry, hn::Set(di, 1))));
  g = hn::IfThenElseZero(shows, hn::GatherIndex(df, o.labelTable, hn::Add(entry, hn::Set(di, 2))));
  b = hn::IfThenElseZero(shows, hn::GatherIndex(df, o.labelTable, hn::Add(entry, hn::Set(di, 3))));
}

/// Blends one layer's sample (opacity `la`, weighted colour `lr, lg, lb`: 0 where it shows
/// nothing) into what the layers below give, as `blendLayer`.
HWY_INLINE void blendOverlay(LayerBlend blend, VF la, VF lr, VF lg, VF lb, VF& alpha, VF& r, VF& g,
                             VF& b) {
  const DF df;
  switch (blend) {
    case LayerBlend::Over: {
      const VF keep = hn::Sub(hn::Set(df, 1.0f), la);
      r = hn::MulAdd(keep, r, lr), g = hn::MulAdd(keep, g, lg), b = hn::MulAdd(keep, b, lb);
      alpha = hn::MulAdd(keep, alpha, la);
      return;
    }
    case LayerBlend::Add:
      r = hn::Add(r, lr), g = hn::Add(g, lg), b = hn::Add(b, lb), alpha = hn::Add(alpha, la);
      return;
    case LayerBlend::Max: {
      const MF more = hn::Gt(la, alpha);
      r = hn::IfThenElse(more, lr, r), g = hn::IfThenElse(more, lg, g);
      b = hn::IfThenElse(more, lb, b), alpha = hn::IfThenElse(more, la, alpha);
      return;
    }
  }
}

/// Gradient shading factors of a packet (as the reference's `shadingAt`): central differences
/// of the clamped trilinear interpolant at ±1 voxel, taken to world space, cosine with the ray.
HWY_NOINLINE VF shadeFactors(const KernelScene& sc, const VF p[3], const VF direction[3]) {
  const DF df;
  MF ignored;
  VF gVoxel[3];
  for (int a = 0; a < 3; ++a) {
    VF plus[3] = {p[0], p[1], p[2]}, minus[3] = {p[0], p[1], p[2]};
    plus[a] = hn::Add(p[a], hn::Set(df, 1.0f));
    minus[a] = hn::Sub(p[a], hn::Set(df, 1.0f));
    gVoxel[a] = hn::Mul(hn::Set(df, 0.5f), hn::Sub(sampleTrilinear(sc.anatomy, plus, ignored),
                                                   sampleTrilinear(sc.anatomy, minus, ignored)));
  }
  VF dotL = hn::Zero(df), norm2 = hn::Set(df, sc.shadeEpsilon * sc.shadeEpsilon);
  for (int j = 0; j < 3; ++j) {
    VF w = hn::Mul(gVoxel[0], hn::Set(df, sc.voxelFromWorldLinear[0][j]));
    w = hn::MulAdd(gVoxel[1], hn::Set(df, sc.voxelFromWorldLinear[1][j]), w);
    w = hn::MulAdd(gVoxel[2], hn::Set(df, sc.voxelFromWorldLinear[2][j]), w);
    dotL = hn::MulAdd(w, direction[j], dotL);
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

}  // namespace boldray::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // BOLDRAY_BACKENDS_CPU_KERNEL_SAMPLING_INL_H_
