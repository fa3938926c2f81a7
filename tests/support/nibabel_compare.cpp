#include "support/nibabel_compare.h"

#include <gtest/gtest.h>

#include <cmath>

#include "boldray/io/nifti_transform.h"
#include "boldray/volume/world_transform.h"

namespace boldray::test {
namespace {

void expectMatrixNear(const Mat4& ours, const nlohmann::json& theirs, const std::string& what) {
  ASSERT_TRUE(theirs.is_array()) << what;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(ours.m[r][c], theirs[r][c].get<double>(), 1e-4)
          << what << "[" << r << "][" << c << "]";
}

}  // namespace

void expectMatchesNibabel(const std::string& path, const io::NiftiImage& image,
                          const nlohmann::json& o) {
  SCOPED_TRACE(path);
  const io::NiftiHeader& h = image.header();
  const auto shape = o["shape"].get<std::vector<std::int64_t>>();
  ASSERT_EQ(static_cast<std::int64_t>(shape.size()), h.dim[0]);
  for (std::size_t i = 0; i < shape.size(); ++i) EXPECT_EQ(shape[i], h.dim[i + 1]);
  EXPECT_EQ(o["datatype"].get<std::string>(), std::string(io::dataTypeName(h.datatype)));
  EXPECT_EQ(o["qform_code"].get<int>(), h.qformCode);
  EXPECT_EQ(o["sform_code"].get<int>(), h.sformCode);
  // Effective scaling: nibabel reports (1, 0) where boldray applies none.
  const double slope = h.scalingApplies() ? h.sclSlope : 1.0;
  const double inter = h.scalingApplies() ? h.sclInter : 0.0;
  EXPECT_NEAR(o["slope"].get<double>(), slope, 1e-6 * std::abs(slope));
  EXPECT_NEAR(o["inter"].get<double>(), inter, 1e-6 * (1 + std::abs(inter)));

  Warnings w;
  const WorldTransform chosen = chooseWorldFromVoxel(h, path, w);
  EXPECT_EQ(o["axcodes"].get<std::string>(), orientationLetters(chosen.worldFromVoxel));
  expectMatrixNear(chosen.worldFromVoxel, o["best_affine"], "best affine");
  expectMatrixNear(io::sformWorldFromVoxel(h), o["sform"], "sform");
  if (auto q = io::qformWorldFromVoxel(h); q && !o["qform"].is_null())
    expectMatrixNear(*q, o["qform"], "qform");

  std::vector<float> values(static_cast<std::size_t>(h.voxelsPerVolume * h.volumes));
  io::convertToFloat(h, image.bytes(), values.data());
  for (const auto& pick : o["values"]) {
    const auto i = pick[0].get<std::size_t>();
    if (pick[1].is_null()) {
      EXPECT_FALSE(std::isfinite(values[i])) << "voxel " << i;
    } else {
      const double v = pick[1].get<double>();
      EXPECT_NEAR(values[i], v, 1e-4 * (1 + std::abs(v))) << "voxel " << i;
    }
  }
}

}  // namespace boldray::test
