// The ceiling for the fast renderer's inner loop: trilinear samples per second per core when
// all that is done is the gathers and 7 lerps of a sample, along rays through a 256×256×128
// volume (the structural volume of both datasets): float voxels with 8 gathers per sample, and
// int16 voxels with 4 gathers that each read a voxel and its +x neighbour (what the renderer
// does for integer anatomy).

#include <benchmark/benchmark.h>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "gather_benchmark.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

HWY_BEFORE_NAMESPACE();
namespace boldray::bench::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Trilinear samples along `rays` rays of `steps` samples, 1 voxel apart, lanes = consecutive
/// samples. `T` float: 8 gathers; int16: 4 paired 32-bit gathers. Returns a checksum.
template <typename T>
float TrilinearAlongRays(const T* volume, int nx, int ny, int nz, int rays, int steps) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const int lanes = static_cast<int>(hn::Lanes(df));
  auto sum = hn::Zero(df);
  for (int r = 0; r < rays; ++r) {
    // A fixed set of ray directions through the volume centre.
    const float a = 0.7f * r, b = 0.3f * r;
    const float d[3] = {std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b)};
    const float o[3] = {nx / 2.f - d[0] * nz / 2, ny / 2.f - d[1] * nz / 2,
                        nz / 2.f - d[2] * nz / 2};
    for (int k = 0; k < steps; k += lanes) {
      const auto kv = hn::Iota(df, static_cast<float>(k));
      hn::Vec<decltype(df)> frac[3];
      hn::Vec<decltype(di)> idx[3];
      const int dims[3] = {nx, ny, nz};
      for (int c = 0; c < 3; ++c) {
        auto p = hn::MulAdd(kv, hn::Set(df, d[c]), hn::Set(df, o[c]));
        p = hn::Min(hn::Max(p, hn::Zero(df)), hn::Set(df, dims[c] - 2.0f));
        const auto f = hn::Floor(p);
        frac[c] = hn::Sub(p, f);
        idx[c] = hn::ConvertTo(di, f);
      }
      const auto base = hn::Add(
          idx[0], hn::Add(hn::Mul(idx[1], hn::Set(di, nx)), hn::Mul(idx[2], hn::Set(di, nx * ny))));
      const auto one = hn::Set(di, 1), sy = hn::Set(di, nx), sz = hn::Set(di, nx * ny);
      auto lerp = [](auto x, auto y, auto t) { return hn::MulAdd(t, hn::Sub(y, x), x); };
      hn::Vec<decltype(df)> c00, c10, c01, c11;
      if constexpr (std::is_same_v<T, float>) {
        auto g = [&](auto i) { return hn::GatherIndex(df, volume, i); };
        c00 = lerp(g(base), g(hn::Add(base, one)), frac[0]);
        c10 = lerp(g(hn::Add(base, sy)), g(hn::Add(hn::Add(base, sy), one)), frac[0]);
        c01 = lerp(g(hn::Add(base, sz)), g(hn::Add(hn::Add(base, sz), one)), frac[0]);
        c11 = lerp(g(hn::Add(hn::Add(base, sy), sz)),
                   g(hn::Add(hn::Add(hn::Add(base, sy), sz), one)), frac[0]);
      } else {
        const auto* pairs = reinterpret_cast<const std::int32_t*>(volume);
        auto pairLerp = [&](auto i) {
          const auto pair = hn::GatherOffset(di, pairs, hn::ShiftLeft<1>(i));
          return lerp(hn::ConvertTo(df, hn::ShiftRight<16>(hn::ShiftLeft<16>(pair))),
                      hn::ConvertTo(df, hn::ShiftRight<16>(pair)), frac[0]);
        };
        c00 = pairLerp(base);
        c10 = pairLerp(hn::Add(base, sy));
        c01 = pairLerp(hn::Add(base, sz));
        c11 = pairLerp(hn::Add(hn::Add(base, sy), sz));
      }
      sum = hn::Add(sum, lerp(lerp(c00, c10, frac[1]), lerp(c01, c11, frac[1]), frac[2]));
    }
  }
  return hn::GetLane(hn::SumOfLanes(df, sum));
}

float TrilinearAlongRaysImpl(const float* volume, int nx, int ny, int nz, int rays, int steps) {
  return TrilinearAlongRays(volume, nx, ny, nz, rays, steps);
}
float PairedTrilinearAlongRaysImpl(const std::int16_t* volume, int nx, int ny, int nz, int rays,
                                   int steps) {
  return TrilinearAlongRays(volume, nx, ny, nz, rays, steps);
}

const char* TargetNameImpl() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace boldray::bench::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace boldray::bench {
HWY_EXPORT(TrilinearAlongRaysImpl);
HWY_EXPORT(PairedTrilinearAlongRaysImpl);
HWY_EXPORT(TargetNameImpl);

/// Samples per second of the gather loop: float voxels (8 gathers a sample) or int16 (4 paired).
template <typename T>
void BM_GatherCeiling(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = nx, nz = nx / 2, rays = 512,
            steps = 256;  // clamped to the box
  // One voxel of padding: an int16 pair read at the last voxel takes 2 bytes past it.
  std::vector<T> volume(static_cast<std::size_t>(nx) * ny * nz + 1);
  for (std::size_t i = 0; i < volume.size(); ++i) volume[i] = static_cast<T>(i % 1021);
  for (auto _ : state) {
    if constexpr (std::is_same_v<T, float>)
      benchmark::DoNotOptimize(
          HWY_DYNAMIC_DISPATCH(TrilinearAlongRaysImpl)(volume.data(), nx, ny, nz, rays, steps));
    else
      benchmark::DoNotOptimize(HWY_DYNAMIC_DISPATCH(PairedTrilinearAlongRaysImpl)(
          volume.data(), nx, ny, nz, rays, steps));
  }
  state.SetItemsProcessed(state.iterations() * rays * steps);  // items = samples
  state.SetLabel(HWY_DYNAMIC_DISPATCH(TargetNameImpl)());
}
BENCHMARK_TEMPLATE(BM_GatherCeiling, float)
    ->Arg(64)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_GatherCeiling, std::int16_t)
    ->Arg(64)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond);

}  // namespace boldray::bench
#endif
