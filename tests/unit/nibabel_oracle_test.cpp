// Real files, nibabel as the oracle: the chosen affine must equal nibabel's best affine.
// nibabel's answer is computed in the test run (tests/oracle/nibabel_oracle.py), never pasted.

#include <gtest/gtest.h>

#include "boldray/io/nifti_reader.h"
#include "boldray/volume/world_transform.h"
#include "support/test_support.h"

namespace boldray {
namespace {

class RealFile : public testing::TestWithParam<std::string> {};

TEST_P(RealFile, AffineDimsAndValuesEqualNibabel) {
  const std::string path = GetParam();
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing: run scripts/install-deps.sh";
  const io::NiftiImage image = io::readNifti(path);
  const io::NiftiHeader& h = image.header();
  Warnings warnings;
  const WorldTransform chosen = chooseWorldFromVoxel(h, path, warnings);
  const nlohmann::json oracle = test::nibabelOracle(path);

  const auto shape = oracle["shape"].get<std::vector<std::int64_t>>();
  ASSERT_EQ(static_cast<std::int64_t>(shape.size()), h.dim[0]);
  for (std::size_t i = 0; i < shape.size(); ++i) EXPECT_EQ(shape[i], h.dim[i + 1]);
  EXPECT_EQ(oracle["datatype"].get<std::string>(), std::string(io::dataTypeName(h.datatype)));
  EXPECT_EQ(oracle["qform_code"].get<int>(), h.qformCode);
  EXPECT_EQ(oracle["sform_code"].get<int>(), h.sformCode);
  EXPECT_EQ(oracle["axcodes"].get<std::string>(), orientationLetters(chosen.worldFromVoxel));

  const auto best = oracle["best_affine"].get<std::vector<std::vector<double>>>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(chosen.worldFromVoxel.m[r][c], best[r][c], 1e-4)
          << "affine[" << r << "][" << c << "]";

  std::vector<float> values(static_cast<std::size_t>(h.voxelsPerVolume * h.volumes));
  io::convertToFloat(h, image.data, values.data());
  for (const auto& pick : oracle["values"]) {
    const auto i = pick[0].get<std::size_t>();
    if (pick[1].is_null())
      EXPECT_TRUE(std::isnan(values[i])) << "voxel " << i;
    else
      EXPECT_NEAR(values[i], pick[1].get<double>(), 1e-3 * (1 + std::abs(pick[1].get<double>())))
          << "voxel " << i;
  }
}

std::vector<std::string> realFiles() {
  const std::string nib = test::nibabelDataDir() + "/";
  const std::string mricron = "/usr/share/mricron/templates/";
  return {nib + "anatomical.nii",        nib + "functional.nii",   nib + "example4d.nii.gz",
          nib + "example_nifti2.nii.gz", nib + "standard.nii.gz",  nib + "resampled_anat_moved.nii",
          mricron + "ch2bet.nii.gz",     mricron + "jhu189.nii.gz"};
}

std::string fileLabel(const testing::TestParamInfo<std::string>& info) {
  std::string name = std::filesystem::path(info.param).filename().string();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Debian, RealFile, testing::ValuesIn(realFiles()), fileLabel);

TEST(RealFileWarnings, AtlasWithQformSformHandednessConflictWarnsLoudly) {
  const std::string path = "/usr/share/mricron/templates/jhu189.nii.gz";
  Warnings warnings;
  const auto info = io::readNiftiInfo(path);
  chooseWorldFromVoxel(info.header, path, warnings);
  std::string all;
  for (const auto& w : warnings) all += w;
  EXPECT_NE(all.find("handedness"), std::string::npos) << all;
}

}  // namespace
}  // namespace boldray
