// Real files, nibabel as the oracle: the chosen affine must equal nibabel's best affine.
// nibabel's answer is computed in the test run (tests/oracle/nibabel_oracle.py), never pasted.

#include <gtest/gtest.h>

#include "boldray/io/nifti_reader.h"
#include "boldray/volume/world_transform.h"
#include "support/nibabel_compare.h"
#include "support/test_support.h"

namespace boldray {
namespace {

class RealFile : public testing::TestWithParam<std::string> {};

TEST_P(RealFile, AffineDimsAndValuesEqualNibabel) {
  const std::string path = GetParam();
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing: run scripts/install-deps.sh";
  test::expectMatchesNibabel(path, io::readNifti(path), test::nibabelOracle(path));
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
