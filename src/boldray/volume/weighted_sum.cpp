// Highway compiles this file once per SIMD target (foreach_target.h re-includes it).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "boldray/volume/weighted_sum.cpp"
// foreach_target.h must come first, then the per-target headers: not sorted.
// clang-format off
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// clang-format on

#include "boldray/volume/weighted_sum.h"

HWY_BEFORE_NAMESPACE();
namespace boldray::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_HAVE_FLOAT64
using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;  // as many floats as doubles
#endif

void AddWeightedImpl(const float* values, std::size_t n, double weight, double* sum) {
  std::size_t i = 0;
#if HWY_HAVE_FLOAT64  // (WASM's Highway 1.0.3 has no double vectors: the loop below)
  const DD dd;
  const DF df;
  const std::size_t lanes = hn::Lanes(dd);
  const auto w = hn::Set(dd, weight);
  // Mul then Add, never MulAdd: a fused multiply-add would round differently from the scalar sum.
  for (; i + lanes <= n; i += lanes) {
    const auto v = hn::PromoteTo(dd, hn::LoadU(df, values + i));
    hn::StoreU(hn::Add(hn::LoadU(dd, sum + i), hn::Mul(w, v)), dd, sum + i);
  }
#endif
  for (; i < n; ++i) sum[i] += weight * values[i];
}

void DivideIntoFloatsImpl(const double* sum, std::size_t n, double divisor, float* out) {
  std::size_t i = 0;
#if HWY_HAVE_FLOAT64
  const DD dd;
  const DF df;
  const std::size_t lanes = hn::Lanes(dd);
  const auto d = hn::Set(dd, divisor);
  for (; i + lanes <= n; i += lanes)
    hn::StoreU(hn::DemoteTo(df, hn::Div(hn::LoadU(dd, sum + i), d)), df, out + i);
#endif
  for (; i < n; ++i) out[i] = static_cast<float>(sum[i] / divisor);
}

}  // namespace boldray::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace boldray {

HWY_EXPORT(AddWeightedImpl);
HWY_EXPORT(DivideIntoFloatsImpl);

void addWeighted(const float* values, std::size_t n, double weight, double* sum) {
  HWY_DYNAMIC_DISPATCH(AddWeightedImpl)(values, n, weight, sum);
}

void divideIntoFloats(const double* sum, std::size_t n, double divisor, float* out) {
  HWY_DYNAMIC_DISPATCH(DivideIntoFloatsImpl)(sum, n, divisor, out);
}

}  // namespace boldray
#endif
