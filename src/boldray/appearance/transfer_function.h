#pragma once
// Classification inputs (paper, "Classification" and "Initializing the Volume Raycaster"): an
// opacity table built once over normalized intensity, and a window [min, max] that maps data
// values onto it. Moving the window changes two numbers, never the table.

#include <array>

#include "boldray/appearance/colormap.h"

namespace boldray {

/// Intensity window in data units; values outside it are fully transparent.
struct Window {
  double min = 0, max = 1;

  bool contains(double v) const { return v >= min && v <= max; }
  /// Position of `v` inside the window, 0 at `min`, 1 at `max`.
  double normalize(double v) const { return max > min ? (v - min) / (max - min) : 0.5; }
  bool operator==(const Window&) const = default;
};

/// The paper's opacity transfer function: a Gaussian ("normal distribution") over the window,
/// peak 1 at its centre, σ = 1/6 of the window, so exp(-4.5) ≈ 0.011 at both ends.
class OpacityTable {
 public:
  static constexpr int kEntries = 1025;  // odd: the centre is an entry, so the peak is exactly 1
  /// σ of the Gaussian as a fraction of the window width.
  static constexpr double kSigma = 1.0 / 6.0;

  OpacityTable();
  /// Opacity at normalized intensity `t` ∈ [0, 1], linear between entries; 0 outside.
  double lookup(double t) const;
  const std::array<float, kEntries>& table() const { return table_; }

 private:
  std::array<float, kEntries> table_{};
};

/// Opacity correction for the sampling distance: an opacity defined per unit step applied over
/// `stepRatio` units, α' = 1 − (1 − α)^stepRatio.
double correctOpacity(double alpha, double stepRatio);

}  // namespace boldray
