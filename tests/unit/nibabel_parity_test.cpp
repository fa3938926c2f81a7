// nibabel parity: every NIfTI file shipped by python3-nibabel, python3-nipy and mricron-data,
// read by boldray and by nibabel (the oracle, run here). Accepted files must agree on dims,
// datatype, scaling, qform, sform, the chosen affine (≤ 1e-4 mm) and voxel values; files nibabel
// rejects, or reads as something other than a NIfTI volume (CIFTI, Analyze), boldray rejects.

#include <gtest/gtest.h>

#include <filesystem>

#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_transform.h"
#include "boldray/volume/world_transform.h"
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

void expectMatrixNear(const Mat4& ours, const nlohmann::json& theirs, const std::string& what) {
  ASSERT_TRUE(theirs.is_array()) << what;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(ours.m[r][c], theirs[r][c].get<double>(), 1e-4)
          << what << "[" << r << "][" << c << "]";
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
    expectMatrixNear(chosen.worldFromVoxel, o["best_affine"], "best affine");
    expectMatrixNear(io::sformWorldFromVoxel(h), o["sform"], "sform");
    if (auto q = io::qformWorldFromVoxel(h); q && !o["qform"].is_null())
      expectMatrixNear(*q, o["qform"], "qform");
    std::vector<float> values(static_cast<std::size_t>(h.voxelsPerVolume * h.volumes));
    io::convertToFloat(h, image.data, values.data());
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
  EXPECT_GE(accepted, 20);
  EXPECT_GE(rejected, 3);  // the CIFTI file, the Analyze header, headers without their images
}

}  // namespace
}  // namespace boldray
