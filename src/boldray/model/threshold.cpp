#include "boldray/model/threshold.h"

#include <algorithm>
#include <cmath>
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

int clusterExtentForFwe(double z, double voxels, const std::array<double, 3>& fwhm, double observed,
                        double alpha) {
  if (!(fwhm[0] >= 1 && fwhm[1] >= 1 && fwhm[2] >= 1) || !(z > 1) || !(voxels > 0)) return 0;
  const double pi = 3.14159265358979323846;
  const double resels = voxels / (fwhm[0] * fwhm[1] * fwhm[2]);
  // The 3D Euler characteristic density of a unit Gaussian field at z, per resel.
  const double density =
      std::pow(4 * std::log(2.0), 1.5) / std::pow(2 * pi, 2) * (z * z - 1) * std::exp(-z * z / 2);
  const double clusters = resels * density;
  const double supra = std::max(voxels * 0.5 * std::erfc(z / std::sqrt(2.0)), observed);
  const double meanSize = supra / clusters;
  const double beta = std::pow(std::tgamma(2.5) / meanSize, 2.0 / 3.0);
  for (int k = 1; k < 1000000; ++k)
    if (1 - std::exp(-clusters * std::exp(-beta * std::pow(double(k), 2.0 / 3.0))) <= alpha)
      return k;
  return 1000000;
}

}  // namespace boldray::model
