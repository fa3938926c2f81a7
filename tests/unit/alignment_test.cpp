// World alignment: sform → qform → pixdim, and the real nibabel anatomical/functional pair.

#include <gtest/gtest.h>

#include "boldray/io/nifti_transform.h"
#include "boldray/volume/functional_series.h"
#include "support/test_support.h"

namespace boldray {
namespace {

void expectNear(Vec3 a, Vec3 b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Alignment, RealPairMapsTheSameWorldPointToBothVolumes) {
  // nibabel's anatomical.nii (2 mm) and functional.nii (4×4×8 mm) share a world frame:
  // anatomical voxel (16,20,12) ↔ world (0,0,8) ↔ functional voxel (8,10,1).
  Warnings warnings;
  const Volume anat = loadStructuralVolume(test::nibabelDataDir() + "/anatomical.nii", warnings);
  FunctionalSeries func = FunctionalSeries::load(test::nibabelDataDir() + "/functional.nii",
                                                 TimePointStorage::OnDemand, warnings);
  const Vec3 world = anat.grid.worldFromVoxel.transformPoint({16, 20, 12});
  expectNear(world, {0, 0, 8}, 1e-4);
  expectNear(func.grid().voxelFromWorld.transformPoint(world), {8, 10, 1}, 1e-4);
  expectNear(anat.grid.voxelFromWorld.transformPoint({0, 0, 8}), {16, 20, 12}, 1e-4);
}

io::NiftiHeader headerWith(int qformCode, int sformCode) {
  io::NiftiWriteSpec spec;
  spec.dims = {10, 12, 14};
  spec.worldFromVoxel.m = {{{-2, 0, 0, 9}, {0, 2, 0, -11}, {0, 0, 2.5, -16}, {0, 0, 0, 1}}};
  spec.qformCode = qformCode;
  spec.sformCode = sformCode;
  const auto bytes = io::encodeNifti(spec, std::vector<std::uint8_t>(10 * 12 * 14 * 2));
  Warnings w;
  return io::parseNiftiHeader(bytes, "test.nii", w);
}

TEST(Alignment, PrefersSformThenQformThenPixdim) {
  Warnings w;
  io::NiftiHeader h = headerWith(1, 2);
  h.srow[0][3] = 100;  // make the two distinguishable
  EXPECT_EQ(chooseWorldFromVoxel(h, "t", w).source, TransformSource::Sform);
  EXPECT_EQ(chooseWorldFromVoxel(h, "t", w).worldFromVoxel.m[0][3], 100);
  EXPECT_NE(w.back().find("differ"), std::string::npos);

  h.sformCode = 0;
  w.clear();
  const WorldTransform q = chooseWorldFromVoxel(h, "t", w);
  EXPECT_EQ(q.source, TransformSource::Qform);
  EXPECT_NEAR(q.worldFromVoxel.m[0][0], -2, 1e-6);
  EXPECT_NEAR(q.worldFromVoxel.m[2][2], 2.5, 1e-6);
  EXPECT_NEAR(q.worldFromVoxel.m[1][3], -11, 1e-6);
  EXPECT_TRUE(w.empty());

  h.qformCode = 0;
  const WorldTransform p = chooseWorldFromVoxel(h, "t", w);
  EXPECT_EQ(p.source, TransformSource::Pixdim);
  EXPECT_NE(w.back().find("left and right are unknown"), std::string::npos);
  // nibabel's base affine: x flipped, centre voxel at the origin.
  expectNear(p.worldFromVoxel.transformPoint({4.5, 5.5, 6.5}), {0, 0, 0}, 1e-9);
  EXPECT_LT(p.worldFromVoxel.m[0][0], 0);
}

TEST(Alignment, SingularSformAndInvalidQuaternionFallBack) {
  Warnings w;
  io::NiftiHeader h = headerWith(1, 1);
  h.srow[2] = {0, 0, 0, 0};
  EXPECT_EQ(chooseWorldFromVoxel(h, "t", w).source, TransformSource::Qform);
  h.quatern = {0.9, 0.9, 0.0};
  EXPECT_EQ(chooseWorldFromVoxel(h, "t", w).source, TransformSource::Pixdim);
  EXPECT_FALSE(io::qformWorldFromVoxel(h));
}

TEST(Alignment, QuaternionRoundTripsAnObliqueLeftHandedMatrix) {
  const double c = std::cos(0.3), s = std::sin(0.3);
  Mat4 m = Mat4::identity();
  m.m = {{{-2 * c, 0, -3 * s, 10}, {0, 2.5, 0, -20}, {-2 * s, 0, 3 * c, 30}, {0, 0, 0, 1}}};
  ASSERT_LT(m.det3(), 0);
  const io::QformParams q = io::qformFromWorldFromVoxel(m);
  io::NiftiHeader h;
  h.quatern = q.quatern;
  h.qoffset = q.qoffset;
  h.pixdim = {q.qfac, q.spacing[0], q.spacing[1], q.spacing[2], 0, 0, 0, 0};
  const auto back = io::qformWorldFromVoxel(h);
  ASSERT_TRUE(back);
  EXPECT_LT(maxAbsDifference(*back, m), 1e-9);
}

TEST(Alignment, FitStretchesOneBoxOntoTheOther) {
  Mat4 anatWorldFromVoxel = Mat4::identity();
  anatWorldFromVoxel.m = {{{-1, 0, 0, 90}, {0, 1, 0, -120}, {0, 0, 1.5, -60}, {0, 0, 0, 1}}};
  const Mat4 fit = fitWorldFromVoxel({64, 64, 24}, {180, 216, 120}, anatWorldFromVoxel);
  expectNear(fit.transformPoint({-0.5, -0.5, -0.5}),
             anatWorldFromVoxel.transformPoint({-0.5, -0.5, -0.5}), 1e-9);
  expectNear(fit.transformPoint({63.5, 63.5, 23.5}),
             anatWorldFromVoxel.transformPoint({179.5, 215.5, 119.5}), 1e-9);
}

TEST(Alignment, OrientationLetters) {
  EXPECT_EQ(orientationLetters(Mat4::scale({-2, 2, 2})), "LAS");
  EXPECT_EQ(orientationLetters(Mat4::scale({1, -1, -1})), "RPI");
  Mat4 sagittal = Mat4::identity();  // voxel x → world A, y → S, z → L
  sagittal.m = {{{0, 0, -1, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 1}}};
  EXPECT_EQ(orientationLetters(sagittal), "ASL");
}

}  // namespace
}  // namespace boldray
