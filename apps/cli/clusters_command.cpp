// `boldray clusters`: where the activity is — the clusters of the picture `render` would draw
// (same options, same defaults), with their peaks and atlas labels, as a table, TSV or JSON.

#include <cstdio>

#include "boldray/engine/clusters.h"
#include "boldray/engine/session.h"
#include "boldray/frontend/command_line.h"
#include "boldray/io/file_bytes.h"
#include "commands.h"

namespace boldray::cli {
namespace {

using namespace engine;

struct ClustersCommandOptions {
  LoadOptions load;
  AppearanceOptions appearance;
  std::optional<double> time;
  std::string atlas, atlasLabels;
  int layer = 0;  ///< 0: the run's activity; N: overlay layer N
  bool json = false, tsv = false;
  std::string output;
  frontend::SceneOptions scene;
};

/// The table for a terminal: aligned columns, the regions after the peak's label.
std::string readableTable(const ClusterTable& table, double threshold, double negative) {
  std::string out;
  char line[1024];
  if (!table.model.empty())
    out += table.model + "\n";
  else if (table.statistic == "value")
    std::snprintf(line, sizeof line, "overlay layer, thresholds +%.4g / -%.4g, connectivity %d\n",
                  threshold, negative, table.connectivity);
  else
    std::snprintf(line, sizeof line, "time point %lld, thresholds +%.4g / -%.4g, connectivity %d\n",
                  static_cast<long long>(table.time), threshold, negative, table.connectivity);
  if (table.model.empty()) out += line;
  if (table.rows.empty()) return out + "no clusters\n";
  std::snprintf(line, sizeof line, "%3s %4s %7s %9s %10s  %-23s %s\n", "id", "sign", "voxels",
                "mm3", table.statistic == "z" ? "peak z" : "peak", "peak x,y,z (mm)",
                table.atlas.empty() ? "" : "peak label");
  out += line;
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const ClusterRow& r = table.rows[k];
    const Cluster& c = r.cluster;
    char where[64];
    std::snprintf(where, sizeof where, "%.1f,%.1f,%.1f", c.peakWorld.x, c.peakWorld.y,
                  c.peakWorld.z);
    std::snprintf(line, sizeof line, "%3zu %4s %7lld %9.1f %10.4g  %-23s %s", k + 1,
                  c.sign > 0 ? "+" : "-", static_cast<long long>(c.voxels), c.volumeMm3,
                  c.peakValue, where, r.peakLabel.c_str());
    out += line;
    for (std::size_t i = 0; i < r.regions.size() && i < 3; ++i) {
      std::snprintf(line, sizeof line, "%s%s %.0f%%", i ? ", " : "  (", r.regions[i].name.c_str(),
                    r.regions[i].percent);
      out += line;
    }
    out += r.regions.empty() ? "\n" : ")\n";
  }
  return out;
}

void runClusters(const ClustersCommandOptions& o) {
  if (!o.scene.saveScene.empty()) {
    frontend::PictureOptions picture{o.appearance, {}, {}};
    picture.shot.time = o.time;
    frontend::writeScene(o.scene.saveScene, o.load, picture, {});
  }
  if (o.json && o.tsv) throw Error("--json and --tsv: give one");
  if (!hasFunctionalInput(o.load) && o.layer == 0)
    throw Error("clusters need --func FILE (or --layer N of an --overlay)");
  Warnings atlasWarnings;
  // A bad atlas fails before the run is read.
  std::optional<LabelAtlas> atlas;
  if (!o.atlas.empty())
    atlas = loadAtlas(o.atlas, o.atlasLabels, atlasWarnings);
  else if (!o.atlasLabels.empty())
    throw Error("--atlas-labels needs --atlas FILE");
  const auto study = loadStudy(o.load);
  printWarnings(study->warnings());
  printWarnings(atlasWarnings);
  const auto resources = study->makeScene(o.appearance, 0);
  printWarnings(resources->warnings);
  const LabelAtlas* labels = atlas ? &*atlas : nullptr;
  const ClusterTable table =
      o.layer > 0 ? overlayClusterTable(*study, *resources, o.layer, labels)
                  : clusterTable(*study, *resources,
                                 o.time ? *o.time : study->defaultTime(*resources), labels);
  const std::string text =
      o.json  ? clusterTableJson(table)
      : o.tsv ? clusterTableTsv(table)
              : readableTable(table, table.positiveThreshold, table.negativeThreshold);
  if (o.output.empty()) {
    std::fputs(text.c_str(), stdout);
    return;
  }
  io::writeFileAtomically(o.output, text);
  const std::string of = o.layer > 0      ? "of overlay layer " + std::to_string(o.layer)
                         : table.time < 0 ? "of the model"
                                          : "at time point " + std::to_string(table.time);
  std::fprintf(stderr, "%s: %zu clusters %s\n", o.output.c_str(), table.rows.size(), of.c_str());
}

}  // namespace

void addClustersCommand(CLI::App& app) {
  auto o = std::make_shared<ClustersCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "clusters", "The clusters of the activity render would show: size, peak, atlas labels");
  frontend::addLoadOptions(*cmd, o->load, true);
  frontend::addAppearanceOptions(*cmd, o->appearance);
  frontend::addSceneOptions(*cmd, o->scene);
  cmd->add_option("--time", o->time,
                  "Time point, 0-based (default: the most active one, as render); a fraction is "
                  "rounded");
  std::string atlasHelp = "Label atlas: a label image, or an installed one by name (";
  const auto installed = installedAtlases();
  for (std::size_t i = 0; i < installed.size(); ++i)
    atlasHelp += (i ? ", " : "") + installed[i].name;
  atlasHelp += installed.empty() ? "none installed: mricron-data)" : ")";
  cmd->add_option("--atlas", o->atlas, atlasHelp);
  cmd->add_option("--atlas-labels", o->atlasLabels,
                  "The atlas's label list ('INDEX NAME' or 'INDEX<TAB>NAME' lines; default: "
                  "the .txt beside the image)");
  cmd->add_option("--layer", o->layer,
                  "The clusters of overlay layer N (1: the first --overlay, a map) at its "
                  "thresholds, instead of the run's activity")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", o->json, "Print JSON (full precision, every region)");
  cmd->add_flag("--tsv", o->tsv, "Print tab-separated values with a header line");
  cmd->add_option("-o,--output", o->output, "Write to this file instead of standard output");
  cmd->callback([o] { runClusters(*o); });
}

}  // namespace boldray::cli
