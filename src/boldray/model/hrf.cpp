#include "boldray/model/hrf.h"

#include <cmath>

#include "boldray/util/error.h"

namespace boldray::model {
namespace {

/// The gamma density of shape `a` and scale `scale`, shifted by `loc`.
double gammaPdf(double x, double a, double loc, double scale) {
  const double z = (x - loc) / scale;
  if (z <= 0) return 0;
  return std::exp((a - 1) * std::log(z) - z - std::lgamma(a)) / scale;
}

struct GammaDifference {
  double delay = 6, undershoot = 16, dispersion = 1, undershootDispersion = 1, ratio = 0.167;
};
constexpr GammaDifference kSpm{};
constexpr GammaDifference kGlover{6, 12, 0.9, 0.9, 0.35};

/// nilearn's `_gamma_difference_hrf`: both densities start one grid step after the onset
/// (`loc = dt`), the grid has round(length / dt) points from 0 to `length`, and the kernel sums
/// to 1.
std::vector<double> gammaDifference(const GammaDifference& g, double tr, int oversampling,
                                    double length, double onset) {
  const double dt = tr / oversampling;
  const auto n = static_cast<std::size_t>(std::llround(length / dt));
  std::vector<double> kernel(n);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = (n > 1 ? length * double(i) / double(n - 1) : 0) - onset;
    kernel[i] =
        gammaPdf(t, g.delay / g.dispersion, dt, g.dispersion) -
        g.ratio * gammaPdf(t, g.undershoot / g.undershootDispersion, dt, g.undershootDispersion);
    sum += kernel[i];
  }
  for (double& k : kernel) k /= sum;
  return kernel;
}

/// (a − b) / step, element by element.
std::vector<double> difference(const std::vector<double>& a, const std::vector<double>& b,
                               double step) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = (a[i] - b[i]) / step;
  return d;
}

}  // namespace

const std::vector<std::string>& hrfNames() {
  static const std::vector<std::string> names = {
      "spm", "spm+derivative", "spm+derivative+dispersion", "glover", "glover+derivative"};
  return names;
}

Hrf hrfFromName(const std::string& name) {
  const auto& names = hrfNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Hrf>(i);
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error("--hrf '" + name + "': unknown (" + list + ")");
}

const std::string& hrfName(Hrf hrf) {
  return hrfNames().at(static_cast<std::size_t>(hrf));
}

std::vector<std::vector<double>> hrfKernels(Hrf hrf, double tr, int oversampling, double length) {
  const bool glover = hrf == Hrf::Glover || hrf == Hrf::GloverDerivative;
  const GammaDifference& g = glover ? kGlover : kSpm;
  std::vector<std::vector<double>> kernels = {gammaDifference(g, tr, oversampling, length, 0)};
  if (hrf == Hrf::Spm || hrf == Hrf::Glover) return kernels;
  // The time derivative: the response against itself 0.1 s later, per second.
  constexpr double kShift = 0.1;
  kernels.push_back(
      difference(kernels[0], gammaDifference(g, tr, oversampling, length, kShift), kShift));
  if (hrf == Hrf::SpmDerivativeDispersion) {
    // The dispersion derivative: against a response 1 % wider, per unit of dispersion.
    constexpr double kWider = 0.01;
    GammaDifference wider = g;
    wider.dispersion += kWider;
    kernels.push_back(
        difference(kernels[0], gammaDifference(wider, tr, oversampling, length, 0), kWider));
  }
  return kernels;
}

std::vector<std::string> hrfSuffixes(Hrf hrf) {
  switch (hrf) {
    case Hrf::Spm:
    case Hrf::Glover:
      return {""};
    case Hrf::SpmDerivative:
    case Hrf::GloverDerivative:
      return {"", "_derivative"};
    case Hrf::SpmDerivativeDispersion:
      return {"", "_derivative", "_dispersion"};
  }
  return {""};
}

}  // namespace boldray::model
