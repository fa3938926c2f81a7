#pragma once
// Haemodynamic response functions: the shape a neural event takes in the BOLD signal. Defined as
// SPM and nilearn define them — a difference of two gamma densities, sampled on a grid of
// TR / oversampling seconds and scaled to sum to 1 — with derivatives by finite differences.

#include <string>
#include <vector>

namespace boldray::model {

enum class Hrf {
  Spm,                      ///< SPM's canonical: peak 6 s, undershoot 16 s, ratio 1/6
  SpmDerivative,            ///< and its time derivative
  SpmDerivativeDispersion,  ///< and its time and dispersion derivatives
  Glover,            ///< Glover (1999): peak 6 s, undershoot 12 s, dispersion 0.9, ratio 0.35
  GloverDerivative,  ///< and its time derivative
};

/// The names on the command line (--hrf), in the enum's order.
const std::vector<std::string>& hrfNames();
Hrf hrfFromName(const std::string& name);  ///< throws an Error listing the names
const std::string& hrfName(Hrf hrf);

/// The kernels of `hrf` (1–3: the response, then its derivatives), each on the grid t = 0 …
/// `lengthSeconds` in steps of about `trSeconds / oversampling` (nilearn's grid).
std::vector<std::vector<double>> hrfKernels(Hrf hrf, double trSeconds, int oversampling,
                                            double lengthSeconds = 32);

/// The suffixes of the regressors an event type makes with `hrf` ("", "_derivative",
/// "_dispersion").
std::vector<std::string> hrfSuffixes(Hrf hrf);

}  // namespace boldray::model
