// `boldray info`: what a NIfTI file holds and where it sits in the world.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_transform.h"
#include "boldray/volume/world_transform.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
};

nlohmann::json matrixJson(const Mat4& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : m.m) rows.push_back(row);
  return rows;
}

void runInfo(const InfoOptions& o) {
  io::NiftiFileInfo info = io::readNiftiInfo(o.path);
  const io::NiftiHeader& h = info.header;
  Warnings warnings = info.warnings;
  const WorldTransform chosen = chooseWorldFromVoxel(h, o.path, warnings);
  std::vector<std::int64_t> dims(h.dim.begin() + 1, h.dim.begin() + 1 + h.dim[0]);
  std::vector<double> pixdim(h.pixdim.begin() + 1, h.pixdim.begin() + 1 + h.dim[0]);
  const std::string orientation = orientationLetters(chosen.worldFromVoxel);

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.path;
    j["data_file"] = info.dataPath;
    j["nifti_version"] = h.version;
    j["byte_order"] = h.bigEndian ? "big" : "little";
    j["dims"] = dims;
    j["datatype"] = dataTypeName(h.datatype);
    j["pixdim"] = pixdim;
    j["repetition_time_s"] = h.repetitionTimeSeconds();
    j["scl_slope"] = h.scalingApplies() ? nlohmann::json(h.sclSlope) : nlohmann::json(nullptr);
    j["scl_inter"] = h.scalingApplies() ? nlohmann::json(h.sclInter) : nlohmann::json(nullptr);
    j["cal_min"] = h.calMin;
    j["cal_max"] = h.calMax;
    j["qform_code"] = h.qformCode;
    j["sform_code"] = h.sformCode;
    j["world_from_voxel"] = matrixJson(chosen.worldFromVoxel);
    j["transform_source"] = transformSourceName(chosen.source);
    j["orientation"] = orientation;
    if (auto q = io::qformWorldFromVoxel(h)) j["qform"] = matrixJson(*q);
    j["sform"] = matrixJson(io::sformWorldFromVoxel(h));
    j["description"] = h.descrip;
    j["warnings"] = warnings;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("file:        %s\n", o.path.c_str());
  if (info.dataPath != o.path) std::printf("data file:   %s\n", info.dataPath.c_str());
  std::printf("format:      NIfTI-%d, %s-endian\n", h.version, h.bigEndian ? "big" : "little");
  std::printf("dims:       ");
  for (auto d : dims) std::printf(" %lld", static_cast<long long>(d));
  std::printf("\ndatatype:    %s\n", std::string(dataTypeName(h.datatype)).c_str());
  std::printf("voxel size:  %g x %g x %g mm\n", h.pixdim[1] * h.mmPerSpatialUnit(),
              h.pixdim[2] * h.mmPerSpatialUnit(), h.pixdim[3] * h.mmPerSpatialUnit());
  if (h.dim[0] >= 4 && h.dim[4] > 1) std::printf("TR:          %g s\n", h.repetitionTimeSeconds());
  if (h.scalingApplies())
    std::printf("scaling:     value = %g * stored + %g\n", h.sclSlope, h.sclInter);
  else
    std::printf("scaling:     none\n");
  std::printf("transform:   %s (qform_code %d, sform_code %d), orientation %s\n",
              std::string(transformSourceName(chosen.source)).c_str(), h.qformCode, h.sformCode,
              orientation.c_str());
  for (const auto& row : chosen.worldFromVoxel.m)
    std::printf("             [%10.4f %10.4f %10.4f %10.4f]\n", row[0], row[1], row[2], row[3]);
  if (!h.descrip.empty()) std::printf("description: %s\n", h.descrip.c_str());
  printWarnings(warnings);
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd =
      app.add_subcommand("info", "Show a NIfTI file's header, transform and orientation");
  cmd->add_option("file", o->path, "NIfTI file (.nii, .nii.gz, .hdr/.img)")->required();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { runInfo(*o); });
}

}  // namespace boldray::cli
