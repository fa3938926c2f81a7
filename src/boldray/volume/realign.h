#pragma once
// Rigid realignment of a run's volumes to a reference volume, as real-time fMRI does it for each
// volume as it arrives (OpenNFT, AFNI's plug_realtime): six parameters (and a global intensity
// scale, so that a scanner's drift is not taken for motion), least squares on the intensities,
// Gauss–Newton on two levels, both volumes smoothed by 3 voxels' FWHM then by 2. As SPM's
// spm_realign, the Jacobian is the reference's (its gradients, once per level), so an iteration
// costs one cubic sample of the moved volume and a few sums per point; a level's points are the
// reference's voxels (every second one on the coarse level) where it shows the head, away from
// the grid's faces.
// Hand-written: Debian's registration toolkits (ITK, elastix) would cost a copy of each volume
// into their image types and back within a 150 ms budget, and the method is a page of arithmetic
// over Eigen's 7 × 7 solve.

#include <array>
#include <vector>

#include "boldray/util/math.h"
#include "boldray/volume/volume.h"

namespace boldray {

/// A rigid motion of the head, as realignment reports it: translations in mm along the world
/// axes and rotations in radians about them, through the reference grid's centre. A point p of
/// the reference is at R (p − c) + c + t in the moved volume, R = Rz·Ry·Rx (x first).
struct RigidMotion {
  Vec3 translationMm;
  Vec3 rotationRad;
  /// The moved volume's world point of each reference world point, around `centreWorld`.
  Mat4 movedFromReference(Vec3 centreWorld) const;
  bool operator==(const RigidMotion&) const = default;
};

/// Power et al. (2012): |Δx| + |Δy| + |Δz| + 50 mm · (|Δα| + |Δβ| + |Δγ|), rotations as arcs on
/// a sphere of 50 mm.
double framewiseDisplacementMm(const RigidMotion& before, const RigidMotion& after);

class Realigner {
 public:
  /// Prepares the pyramid of `reference` (float voxels). Throws an Error for a grid too small
  /// to realign (under 8 voxels along an axis) or a volume with no signal.
  explicit Realigner(const Volume& reference);

  struct Estimate {
    RigidMotion motion;
    int iterations = 0;
    double rmsResidual = 0;     ///< over the finest level's points, in the volume's units
    double intensityScale = 1;  ///< the reference's intensity over the volume's
  };
  /// The motion of `moving` (on the reference's grid) against the reference, starting from
  /// `start` (the previous volume's: heads move slowly).
  Estimate estimate(const Volume& moving, const RigidMotion& start = {}) const;
  /// `moving` resampled onto the reference: at each voxel p, `moving` at the motion's image of
  /// p (trilinear; 0 where that falls outside the grid).
  Volume resample(const Volume& moving, const RigidMotion& motion) const;
  Vec3 centreWorld() const { return centreWorld_; }

 private:
  struct Point {
    Vec3 posWorld;
    double value;
    std::array<double, 6> jacobian;  ///< ∂ value / ∂ (tx, ty, tz, rx, ry, rz)
  };
  struct Level {
    double smoothFwhmMm = 0;
    double marginVoxels = 0;  ///< points this near the grid's faces are left out
    std::vector<Point> points;
  };
  Grid grid_;
  Vec3 centreWorld_;
  std::vector<Level> levels_;  ///< coarse first
};

}  // namespace boldray
