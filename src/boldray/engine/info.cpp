#include "boldray/engine/info.h"

#include <nlohmann/json.hpp>

#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_transform.h"
#include "boldray/volume/world_transform.h"

namespace boldray::engine {
namespace {

nlohmann::json matrixJson(const Mat4& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : m.m) rows.push_back(row);
  return rows;
}

}  // namespace

std::string describeFileJson(const std::string& path) {
  const io::NiftiFileInfo info = io::readNiftiInfo(path);
  const io::NiftiHeader& h = info.header;
  Warnings warnings = info.warnings;
  const WorldTransform chosen = chooseWorldFromVoxel(h, path, warnings);
  nlohmann::json j;
  j["file"] = path;
  j["data_file"] = info.dataPath;
  j["nifti_version"] = h.version;
  j["byte_order"] = h.bigEndian ? "big" : "little";
  j["dims"] = std::vector<std::int64_t>(h.dim.begin() + 1, h.dim.begin() + 1 + h.dim[0]);
  j["datatype"] = dataTypeName(h.datatype);
  j["pixdim"] = std::vector<double>(h.pixdim.begin() + 1, h.pixdim.begin() + 1 + h.dim[0]);
  j["repetition_time_s"] = h.repetitionTimeSeconds();
  j["scl_slope"] = h.scalingApplies() ? nlohmann::json(h.sclSlope) : nlohmann::json(nullptr);
  j["scl_inter"] = h.scalingApplies() ? nlohmann::json(h.sclInter) : nlohmann::json(nullptr);
  j["cal_min"] = h.calMin;
  j["cal_max"] = h.calMax;
  j["qform_code"] = h.qformCode;
  j["sform_code"] = h.sformCode;
  j["world_from_voxel"] = matrixJson(chosen.worldFromVoxel);
  j["transform_source"] = transformSourceName(chosen.source);
  j["orientation"] = orientationLetters(chosen.worldFromVoxel);
  if (auto q = io::qformWorldFromVoxel(h)) j["qform"] = matrixJson(*q);
  j["sform"] = matrixJson(io::sformWorldFromVoxel(h));
  j["description"] = h.descrip;
  j["warnings"] = warnings;
  return j.dump(2);
}

}  // namespace boldray::engine
