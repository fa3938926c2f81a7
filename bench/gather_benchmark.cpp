// The ceiling for the fast renderer's inner loop: trilinear samples per second per core when
// all that is done is the 8 gathers and 7 lerps of a sample, at random-walk positions along
// rays through a 256×256×128 float volume (the structural volume of both datasets).

#include <benchmark/benchmark.h>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "gather_benchmark.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <vector>

HWY_BEFORE_NAMESPACE();
namespace boldray::bench::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Trilinear samples along `rays` rays of `steps` samples, 1 voxel apart, lanes = consecutive
/// samples (as the renderer does). Returns a checksum.
float TrilinearAlongRaysImpl(const float* volume, int nx, int ny, int nz, int rays, int steps) {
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
      auto g = [&](auto i) { return hn::GatherIndex(df, volume, i); };
      const auto c00 = lerp(g(base), g(hn::Add(base, one)), frac[0]);
      const auto c10 = lerp(g(hn::Add(base, sy)), g(hn::Add(hn::Add(base, sy), one)), frac[0]);
      const auto c01 = lerp(g(hn::Add(base, sz)), g(hn::Add(hn::Add(base, sz), one)), frac[0]);
      const auto c11 = lerp(g(hn::Add(hn::Add(base, sy), sz)),
                            g(hn::Add(hn::Add(hn::Add(base, sy), sz), one)), frac[0]);
      sum = hn::Add(sum, lerp(lerp(c00, c10, frac[1]), lerp(c01, c11, frac[1]), frac[2]));
    }
  }
  return hn::GetLane(hn::SumOfLanes(df, sum));
}

const char* TargetNameImpl() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace boldray::bench::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace boldray::bench {
HWY_EXPORT(TrilinearAlongRaysImpl);
HWY_EXPORT(TargetNameImpl);

void BM_TrilinearGatherCeiling(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = nx, nz = nx / 2, rays = 512,
            steps = 256;  // clamped to the box
  std::vector<float> volume(static_cast<std::size_t>(nx) * ny * nz);
  for (std::size_t i = 0; i < volume.size(); ++i) volume[i] = static_cast<float>(i % 1021);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        HWY_DYNAMIC_DISPATCH(TrilinearAlongRaysImpl)(volume.data(), nx, ny, nz, rays, steps));
  state.SetItemsProcessed(state.iterations() * rays * steps);  // items = samples
  state.SetLabel(HWY_DYNAMIC_DISPATCH(TargetNameImpl)());
}
BENCHMARK(BM_TrilinearGatherCeiling)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);

}  // namespace boldray::bench
#endif
