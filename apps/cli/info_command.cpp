// `boldray info`: what a NIfTI file holds and where it sits in the world.

#include <cstdio>

#include "boldray/backends/gl/gl_context.h"
#include "boldray/engine/info.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_transform.h"
#include "boldray/volume/world_transform.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
  bool gpu = false;
};

/// `info --gpu`: the OpenGL context `--renderer gpu` would render with (headless EGL).
void printGpu() {
  const gl::GlInfo gl = gl::headlessGlInfo();
  std::printf("gpu vendor:   %s\ngpu renderer: %s%s\ngpu version:  %s\n", gl.vendor.c_str(),
              gl.renderer.c_str(), gl.isSoftware() ? " (software: correct, not fast)" : "",
              gl.version.c_str());
}

void runInfo(const InfoOptions& o) {
  if (o.gpu) printGpu();
  if (o.path.empty()) {
    if (!o.gpu) throw Error("info: give a NIfTI file (or --gpu)");
    return;
  }
  if (o.json) {
    std::printf("%s\n", engine::describeFileJson(o.path).c_str());
    return;
  }
  io::NiftiFileInfo info = io::readNiftiInfo(o.path);
  const io::NiftiHeader& h = info.header;
  Warnings warnings = info.warnings;
  const WorldTransform chosen = chooseWorldFromVoxel(h, o.path, warnings);
  std::vector<std::int64_t> dims(h.dim.begin() + 1, h.dim.begin() + 1 + h.dim[0]);
  std::vector<double> pixdim(h.pixdim.begin() + 1, h.pixdim.begin() + 1 + h.dim[0]);
  const std::string orientation = orientationLetters(chosen.worldFromVoxel);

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
  cmd->add_option("file", o->path, "NIfTI file (.nii, .nii.gz, .hdr/.img)");
  cmd->add_flag("--gpu", o->gpu,
                "Print the OpenGL vendor, renderer and version that --renderer gpu uses");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { runInfo(*o); });
}

}  // namespace boldray::cli
