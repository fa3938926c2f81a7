// `boldray export`: one HTML file with the web viewer, its engine and the study's files inside,
// opening from disk (file://, no server, no network) on the view `render` would draw.

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "boldray/engine/backends.h"
#include "boldray/engine/session.h"
#include "boldray/frontend/command_line.h"
#include "boldray/frontend/web_export.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/volume/world_transform.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct ExportOptions {
  engine::LoadOptions load;
  engine::AppearanceOptions appearance;
  frontend::CliViewOptions view;
  frontend::ShotOptions shot;
  std::string output, title;
  double maxSizeMb = 0;
  std::string timeWindow;  ///< FIRST:LAST, time points kept (0-based, inclusive)
  int every = 1;           ///< every Nth time point kept
  frontend::SceneOptions scene;
};

/// The run with only the time points `--time-window` and `--every` keep, as a new .nii.gz in
/// memory: the same grid, placement, datatype and scaling, its TR times `every`. A --time among
/// the picture words is moved to the kept time points. Read through the gzip index, one time
/// point at a time, so a long run is never held whole.
frontend::WebExport::Input keptTimePoints(const ExportOptions& o, std::vector<std::string>& words) {
  const io::NiftiImage run = io::readNifti(o.load.funcPath, {.indexGzip = true});
  const io::NiftiHeader& h = run.header();
  const std::int64_t n = h.volumes;
  std::int64_t first = 0, last = n - 1;
  if (!o.timeWindow.empty()) {
    const auto colon = o.timeWindow.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      first = std::stoll(o.timeWindow.substr(0, colon));
      last = std::stoll(o.timeWindow.substr(colon + 1));
    } catch (const std::exception&) {
      throw Error("--time-window: give FIRST:LAST (time points, 0-based), not '" + o.timeWindow +
                  "'");
    }
  }
  if (first < 0 || last >= n || first > last)
    throw Error("--time-window " + std::to_string(first) + ":" + std::to_string(last) + ": " +
                o.load.funcPath + " has time points 0.." + std::to_string(n - 1));
  Warnings warnings;
  io::NiftiWriteSpec spec;
  const std::int64_t kept = (last - first) / o.every + 1;
  spec.dims = {h.dim[1], h.dim[2], h.dim[3], kept};
  spec.datatype = h.datatype;
  spec.worldFromVoxel = chooseWorldFromVoxel(h, o.load.funcPath, warnings).worldFromVoxel;
  spec.repetitionTimeSeconds = h.repetitionTimeSeconds() * o.every;
  if (h.scalingApplies()) spec.sclSlope = h.sclSlope, spec.sclInter = h.sclInter;
  spec.calMin = h.calMin;
  spec.calMax = h.calMax;
  spec.description = h.descrip;
  const std::int64_t volumeBytes = h.dataBytes / std::max<std::int64_t>(1, n);
  std::vector<std::uint8_t> voxels(static_cast<std::size_t>(kept * volumeBytes));
  for (std::int64_t k = 0; k < kept; ++k)
    run.copyBytes((first + k * o.every) * volumeBytes,
                  {voxels.data() + k * volumeBytes, static_cast<std::size_t>(volumeBytes)});
  for (std::size_t i = 0; i + 1 < words.size(); ++i)
    if (words[i] == "--time") {
      const double t = (std::stod(words[i + 1]) - static_cast<double>(first)) / o.every;
      if (t < 0 || t > static_cast<double>(kept - 1))
        throw Error("--time " + words[i + 1] + " is not among the time points kept");
      words[i + 1] = std::to_string(t);
    }
  std::string name = std::filesystem::path(o.load.funcPath).filename().string();
  for (const char* ext : {".nii.gz", ".nii"})
    if (name.ends_with(ext)) name.resize(name.size() - std::strlen(ext));
  return {name + "_t" + std::to_string(first) + "-" + std::to_string(last) +
              (o.every > 1 ? "-every" + std::to_string(o.every) : "") + ".nii.gz",
          io::gzipCompress(io::encodeNifti(spec, voxels), 6)};
}

void runExport(const ExportOptions& o) {
  if (!o.scene.saveScene.empty())
    frontend::writeScene(o.scene.saveScene, o.load, {o.appearance, o.view, o.shot}, {});
  // The page's engine parses the same words: a view `render` refuses is refused here first.
  const std::string site = frontend::webSiteFolder();
  const engine::ViewOptions viewOptions = o.view.resolve();
  engine::checkRendererName(viewOptions.renderer);
  const auto study = loadStudy(o.load);
  printWarnings(study->warnings());
  engine::RenderSession(*study).set(o.appearance, viewOptions, o.shot.mode, o.shot.time);
  frontend::WebExport page;
  page.anatomy = frontend::webInputFromFile(o.load.anatPath);
  frontend::splitRenderWords(commandArguments(), page.loadWords, page.pictureWords);
  frontend::addLoadInputs(o.load, page);
  const bool downsample = !o.timeWindow.empty() || o.every > 1;
  if (downsample && o.load.funcPath.empty()) throw Error("--time-window and --every need --func");
  if (!o.load.funcPath.empty())
    page.functional.push_back(downsample ? keptTimePoints(o, page.pictureWords)
                                         : frontend::webInputFromFile(o.load.funcPath));
  page.title = o.title.empty()
                   ? "boldray: " + page.anatomy.name +
                         (page.functional.empty() ? "" : " + " + page.functional[0].name)
                   : o.title;
  const std::string html = frontend::exportedPage(site, page);
  const double megabytes = static_cast<double>(html.size()) / 1e6;
  if (o.maxSizeMb > 0 && megabytes > o.maxSizeMb) {
    char text[256];
    std::snprintf(
        text, sizeof text,
        "%s: the page would be %.1f MB, more than --max-size %.1f MB (its files are "
        "%.1f MB)",
        o.output.c_str(), megabytes, o.maxSizeMb,
        static_cast<double>(page.anatomy.bytes.size() +
                            (page.functional.empty() ? 0 : page.functional[0].bytes.size())) /
            1e6);
    throw Error(text);
  }
  io::writeFileAtomically(o.output, html);
  std::fprintf(stderr, "%s: %.1f MB, opens from disk in a browser (no server, no network)\n",
               o.output.c_str(), megabytes);
}

}  // namespace

void addExportCommand(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Write one HTML file with the web viewer and the study inside: it opens from disk in a "
      "browser (no server, no network) on the view render would draw");
  frontend::addLoadOptions(*cmd, o->load, true);
  frontend::addShotOptions(*cmd, o->shot);
  frontend::addAppearanceOptions(*cmd, o->appearance);
  frontend::addViewOptions(*cmd, o->view);
  frontend::addSceneOptions(*cmd, o->scene);
  cmd->add_option("-o,--output", o->output, "Output HTML file")->required();
  cmd->add_option("--max-size", o->maxSizeMb,
                  "Refuse to write a page larger than this many MB (saying the size it needs)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--title", o->title, "The page's title (default: the files' names)");
  cmd->add_option("--time-window", o->timeWindow,
                  "Only time points FIRST:LAST of the run (0-based, inclusive): a smaller file");
  cmd->add_option("--every", o->every, "Only every Nth time point of the run (its TR times N)")
      ->check(CLI::Range(1, 100000));
  cmd->callback([o] { runExport(*o); });
}

}  // namespace boldray::cli
