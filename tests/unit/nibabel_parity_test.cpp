// nibabel parity: every NIfTI file shipped by python3-nibabel, python3-nipy and mricron-data,
// read by boldray and by nibabel (the oracle, run here). Accepted files must agree on dims,
// datatype, scaling, qform, sform, the chosen affine (≤ 1e-4 mm) and voxel values; files nibabel
// rejects, or reads as something other than a NIfTI volume (CIFTI, Analyze), boldray rejects.

#include <gtest/gtest.h>

#include <filesystem>

#include "boldray/io/nifti_reader.h"
#include "support/nibabel_compare.h"
#include "support/test_support.h"

namespace boldray {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> shippedNiftiFiles() {
  std::vector<std::string> files;
  for (const char* dir : {"/usr/lib/python3/dist-packages/nibabel/tests/data",
                          "/usr/lib/python3/dist-packages/nipy", "/usr/share/mricron"}) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string name = it->path().filename().string();
      auto ends = [&](const char* s) { return name.size() >= strlen(s) && name.ends_with(s); };
      if (it->is_regular_file() &&
          (ends(".nii") || ends(".nii.gz") || ends(".hdr") || ends(".hdr.gz")))
        files.push_back(it->path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(NibabelParity, EveryShippedFile) {
  const std::vector<std::string> files = shippedNiftiFiles();
  ASSERT_GE(files.size(), 20u) << "install python3-nibabel, python3-nipy and mricron-data";
  const nlohmann::json oracle = test::nibabelOracleMany(files);
  ASSERT_EQ(oracle.size(), files.size());
  int accepted = 0, rejected = 0;
  for (const auto& o : oracle) {
    const std::string path = o["path"];
    SCOPED_TRACE(path);
    const std::string status = o["status"];
    if (status != "ok") {
      // nibabel rejects it, or it is CIFTI / Analyze: not a NIfTI volume for boldray either.
      EXPECT_THROW(io::readNifti(path), Error) << status << " " << o.value("kind", "");
      ++rejected;
      continue;
    }
    io::NiftiImage image;
    try {
      image = io::readNifti(path);
    } catch (const Error& e) {
      ADD_FAILURE() << "nibabel reads it, boldray says: " << e.what();
      continue;
    }
    ++accepted;
    test::expectMatchesNibabel(path, image, o);
  }
  EXPECT_GE(accepted, 20);
  EXPECT_GE(rejected, 3);  // the CIFTI file, the Analyze header, headers without their images
}

}  // namespace
}  // namespace boldray
