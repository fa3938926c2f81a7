#pragma once
// The arithmetic of a weighted sum of time points (temporal smoothing), on the widest SIMD the
// CPU has: the sums are in double, each term a multiply then an add, so every target rounds as
// the scalar loops of `smoothOverTime` do.

#include <cstddef>

namespace boldray {

/// sum[i] += weight * values[i] for i < n.
void addWeighted(const float* values, std::size_t n, double weight, double* sum);

/// out[i] = float(sum[i] / divisor) for i < n.
void divideIntoFloats(const double* sum, std::size_t n, double divisor, float* out);

}  // namespace boldray
