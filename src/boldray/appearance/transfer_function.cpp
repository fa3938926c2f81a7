#include "boldray/appearance/transfer_function.h"

#include <algorithm>
#include <cmath>

namespace boldray {

OpacityTable::OpacityTable() {
  for (int i = 0; i < kEntries; ++i) {
    const double t = static_cast<double>(i) / (kEntries - 1);
    const double z = (t - 0.5) / kSigma;
    table_[i] = static_cast<float>(std::exp(-0.5 * z * z));
  }
}

double OpacityTable::lookup(double t) const {
  if (!(t >= 0.0 && t <= 1.0)) return 0.0;
  const double x = t * (kEntries - 1);
  const int i = std::min(static_cast<int>(x), kEntries - 2);
  const double f = x - i;
  return table_[i] * (1 - f) + table_[i + 1] * f;
}

double correctOpacity(double alpha, double stepRatio) {
  if (stepRatio == 1.0) return alpha;
  return 1.0 - std::pow(1.0 - std::clamp(alpha, 0.0, 1.0), stepRatio);
}

}  // namespace boldray
