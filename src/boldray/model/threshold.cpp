#include "boldray/model/threshold.h"

#include <algorithm>
#include <cstdio>

namespace boldray::model {

std::string heightThresholdText(const HeightThreshold& t) {
  char text[64];
  switch (t.control) {
    case HeightControl::Z:
      std::snprintf(text, sizeof text, "z > %g", t.value);
      break;
    case HeightControl::P:
      std::snprintf(text, sizeof text, "p < %g (uncorrected)", t.value);
      break;
    case HeightControl::Fdr:
      std::snprintf(text, sizeof text, "FDR q < %g", t.value);
      break;
    case HeightControl::Bonferroni:
      std::snprintf(text, sizeof text, "Bonferroni p < %g", t.value);
      break;
  }
  return text;
}

double fdrCutoff(std::span<const float> p, double q) {
  std::vector<float> sorted(p.begin(), p.end());
  std::sort(sorted.begin(), sorted.end());
  const double m = double(sorted.size());
  // The step-up rule: the last k (1-based) whose p_(k) ≤ k·q/m; every smaller p passes too.
  for (std::size_t k = sorted.size(); k-- > 0;)
    if (double(sorted[k]) <= double(k + 1) * q / m) return sorted[k];
  return -1;
}

std::vector<std::uint8_t> passingVoxels(const HeightThreshold& t, std::span<const float> z,
                                        std::span<const float> p) {
  std::vector<std::uint8_t> pass(z.size(), 0);
  if (t.control == HeightControl::Z) {
    for (std::size_t k = 0; k < z.size(); ++k) pass[k] = z[k] >= t.value;
    return pass;
  }
  const double m = double(p.size());
  const double cutoff = t.control == HeightControl::P            ? t.value
                        : t.control == HeightControl::Bonferroni ? t.value / m
                                                                 : fdrCutoff(p, t.value);
  for (std::size_t k = 0; k < p.size(); ++k) pass[k] = double(p[k]) <= cutoff;
  return pass;
}

}  // namespace boldray::model
