// Rigid realignment against motions known exactly: a head-like phantom defined analytically is
// sampled on an EPI grid (64 × 64 × 40, 3 mm, oblique sform) as it lies and as it lies moved,
// so the moved volume has no interpolation in it; the six parameters come back within 0.02 mm
// and 0.02° without noise and within 0.1 mm / 0.1° with a real run's noise (tSNR 50).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "boldray/util/error.h"
#include "boldray/volume/realign.h"

namespace boldray {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180;

Grid epiGrid() {
  Mat4 worldFromVoxel = Mat4::scale({3, 3, 3.3});
  // A little oblique, as a real EPI slab is: 8° about x.
  Mat4 tilt = Mat4::identity();
  tilt.m[1][1] = tilt.m[2][2] = std::cos(8 * kDegree);
  tilt.m[1][2] = -std::sin(8 * kDegree);
  tilt.m[2][1] = std::sin(8 * kDegree);
  worldFromVoxel = Mat4::translation({-94, -110, -60}) * tilt * worldFromVoxel;
  return Grid::make({64, 64, 40}, worldFromVoxel);
}

/// A head: an ellipsoid with a soft edge, brighter and darker blobs inside (sulci, ventricles).
double phantom(Vec3 p) {
  const Vec3 r{p.x / 70, (p.y + 15) / 85, (p.z - 5) / 60};
  const double edge = 1 / (1 + std::exp(-(1 - length(r)) / 0.04));
  double v = 800 * edge;
  const Vec3 blobs[] = {{20, 10, 15}, {-25, -20, 5}, {5, 30, -10}, {-10, -45, 20}, {30, -30, -15}};
  const double amplitude[] = {300, -250, 200, 180, -150};
  for (int b = 0; b < 5; ++b) {
    const Vec3 d = p - blobs[b];
    v += amplitude[b] * edge * std::exp(-dot(d, d) / (2 * 9 * 9));
  }
  return v;
}

/// The phantom moved by `motion`, on `grid`: each voxel's world point q holds the phantom at the
/// reference point that moved there, Rᵀ(q − c − t) + c.
Volume sampled(const Grid& grid, const RigidMotion& motion, double noise, unsigned seed) {
  const std::optional<Mat4> referenceFromMoved =
      inverseAffine(motion.movedFromReference(grid.centreWorld()));
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0, noise);
  Volume v{grid, std::vector<float>(std::size_t(grid.voxelCount())), nullptr};
  std::size_t at = 0;
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i, ++at) {
        const Vec3 q = grid.worldFromVoxel.transformPoint({double(i), double(j), double(k)});
        v.voxels[at] = float(phantom(referenceFromMoved->transformPoint(q)) +
                             (noise > 0 ? normal(random) : 0));
      }
  return v;
}

void expectRecovered(const RigidMotion& truth, const RigidMotion& found, double mm,
                     double degrees) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(found.translationMm[a], truth.translationMm[a], mm) << "translation " << a;
    EXPECT_NEAR(found.rotationRad[a] / kDegree, truth.rotationRad[a] / kDegree, degrees)
        << "rotation " << a;
  }
}

const RigidMotion kMotions[] = {
    {{0.5, 0, 0}, {0, 0, 0}},
    {{0, -1.2, 0.8}, {0, 0, 0}},
    {{0, 0, 0}, {1.5 * kDegree, 0, 0}},
    {{0, 0, 0}, {0, -2 * kDegree, 1 * kDegree}},
    {{2.5, -1.5, 3}, {2 * kDegree, 1.5 * kDegree, -2.5 * kDegree}},
};

TEST(Realign, RecoversKnownMotionsExactlyWithoutNoise) {
  const Grid grid = epiGrid();
  const Realigner realigner(sampled(grid, {}, 0, 1));
  for (const RigidMotion& truth : kMotions) {
    const Realigner::Estimate e = realigner.estimate(sampled(grid, truth, 0, 2));
    // Worst measured: 0.009 (the phantom's edge, 3 mm wide, is aliased on a 3 mm grid: the
    // moved volume is not quite the reference resampled, and the fit splits the difference).
    expectRecovered(truth, e.motion, 0.02, 0.02);
  }
}

TEST(Realign, AGlobalChangeOfIntensityIsNotTakenForMotion) {
  // A scanner's drift: the whole volume 3 % brighter. Where the slab cuts the head, least squares
  // on intensities would take that for a move along z; the estimate's gain takes it.
  const Grid grid = epiGrid();
  const Realigner realigner(sampled(grid, {}, 0, 1));
  const RigidMotion truth{{0.4, 0, -0.7}, {0, 0.5 * kDegree, 0}};
  Volume brighter = sampled(grid, truth, 0, 2);
  for (float& v : brighter.voxels) v *= 1.03f;
  const Realigner::Estimate e = realigner.estimate(brighter);
  expectRecovered(truth, e.motion, 0.02, 0.02);
  EXPECT_NEAR(e.intensityScale, 1 / 1.03, 1e-3);
}

TEST(Realign, RecoversKnownMotionsWithinATenthWithARealRunsNoise) {
  // tSNR 50 in the brain (σ 16 on 800): a real 3T run's.
  const Grid grid = epiGrid();
  const Realigner realigner(sampled(grid, {}, 16, 1));
  unsigned seed = 10;
  for (const RigidMotion& truth : kMotions) {
    const Realigner::Estimate e = realigner.estimate(sampled(grid, truth, 16, ++seed));
    expectRecovered(truth, e.motion, 0.1, 0.1);
    EXPECT_LT(e.rmsResidual, 16 * 1.6);  // the noise of two volumes, smoothed: no misfit left
  }
}

TEST(Realign, TheResampledVolumeIsTheReference) {
  const Grid grid = epiGrid();
  const Volume reference = sampled(grid, {}, 0, 1);
  const Realigner realigner(reference);
  const RigidMotion truth{{1.5, -1, 2}, {1 * kDegree, -1 * kDegree, 2 * kDegree}};
  const Volume moved = sampled(grid, truth, 0, 1);
  const Volume back = realigner.resample(moved, realigner.estimate(moved).motion);
  double before = 0, after = 0, count = 0;
  for (std::size_t i = 0; i < reference.voxels.size(); ++i) {
    if (back.voxels[i] == 0 || reference.voxels[i] < 100) continue;  // outside, or not head
    before += std::pow(moved.voxels[i] - reference.voxels[i], 2);
    after += std::pow(back.voxels[i] - reference.voxels[i], 2);
    count += 1;
  }
  // Trilinear resampling leaves a few units of error at the phantom's edges; the motion left
  // tens of units.
  EXPECT_LT(std::sqrt(after / count), 0.1 * std::sqrt(before / count));
  EXPECT_LT(std::sqrt(after / count), 8.0);
}

TEST(Realign, FramewiseDisplacementIsPowers) {
  const RigidMotion a{{0.1, -0.2, 0.3}, {0.001, 0, -0.002}};
  const RigidMotion b{{0.2, 0.1, 0.3}, {0.003, 0.001, -0.002}};
  EXPECT_NEAR(framewiseDisplacementMm(a, b), 0.1 + 0.3 + 0 + 50 * (0.002 + 0.001), 1e-12);
  EXPECT_EQ(framewiseDisplacementMm(a, a), 0);
}

TEST(Realign, RefusesWhatItCannotRealign) {
  const Grid small = Grid::make({6, 64, 64}, Mat4::identity());
  EXPECT_THROW(Realigner(Volume{small, std::vector<float>(6 * 64 * 64, 1.0f), nullptr}), Error);
  const Grid grid = epiGrid();
  EXPECT_THROW(Realigner(Volume{grid, std::vector<float>(std::size_t(grid.voxelCount())), nullptr}),
               Error);
  const Realigner realigner(sampled(grid, {}, 0, 1));
  const Grid other = Grid::make({64, 64, 30}, grid.worldFromVoxel);
  EXPECT_THROW(realigner.estimate(
                   Volume{other, std::vector<float>(std::size_t(other.voxelCount())), nullptr}),
               Error);
}

}  // namespace
}  // namespace boldray
