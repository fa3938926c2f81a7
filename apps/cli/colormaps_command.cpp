// `boldray colormaps`: the colour maps every --cmap, --func-cmap, --neg-cmap and overlay `cmap=`
// takes (data/colormaps, appearance/colormap.h), with what their files say about them.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "boldray/appearance/colormap.h"
#include "commands.h"

namespace boldray::cli {

void addColormapsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "colormaps",
      "List the colour maps (--cmap NAME, or a NAME.json file of control points): their kind "
      "(sequential, diverging, cyclic, rainbow), lightness and source");
  struct Flags {
    bool json = false, table = false;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_flag("--json", flags->json,
                "As JSON: name, kind, lightness (increasing|decreasing where the map claims it), "
                "source");
  cmd->add_flag("--table", flags->table,
                "With --json: each map's 256 table entries as [r, g, b] in [0, 1]");
  cmd->callback([flags] {
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& name : availableColormaps()) {
      const Colormap map = loadColormap(name);
      const ColormapInfo& info = map.info();
      const char* lightness = info.lightness == Lightness::Increasing   ? "increasing"
                              : info.lightness == Lightness::Decreasing ? "decreasing"
                                                                        : "";
      if (!flags->json) {
        std::printf("%-16s %-12s %-11s %s\n", name.c_str(),
                    std::string(colormapKindName(info.kind)).c_str(), lightness,
                    info.source.c_str());
        continue;
      }
      nlohmann::json row = {
          {"name", name}, {"kind", colormapKindName(info.kind)}, {"source", info.source}};
      if (*lightness) row["lightness"] = lightness;
      if (flags->table) {
        nlohmann::json entries = nlohmann::json::array();
        for (const Rgb& c : map.table()) entries.push_back({c.r, c.g, c.b});
        row["table"] = std::move(entries);
      }
      rows.push_back(std::move(row));
    }
    if (flags->json) std::printf("%s\n", rows.dump().c_str());
  });
}

}  // namespace boldray::cli
