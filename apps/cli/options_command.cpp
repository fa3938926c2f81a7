// `boldray options`: the option table every front end reads (frontend/command_line.h) — its
// names, types, defaults, choices and help, as JSON with --json, else one line an option.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "boldray/frontend/command_line.h"
#include "commands.h"

namespace boldray::cli {

void addOptionsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "options",
      "The load and picture options of render, view, export, batch, Python and the "
      "web page, from the one table they are parsed with");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "The table as JSON (name, group, type, default, choices, help)");
  cmd->callback([json] {
    const std::string table = frontend::optionTableJson();
    if (*json) {
      std::printf("%s\n", table.c_str());
      return;
    }
    for (const auto& row : nlohmann::json::parse(table)) {
      std::string kind = row["type"].get<std::string>();
      if (row.contains("choices")) {
        kind.clear();
        for (const auto& c : row["choices"])
          kind += (kind.empty() ? "" : "|") + c.get<std::string>();
      }
      std::printf("--%-22s %-8s %-34s %s\n", row["name"].get<std::string>().c_str(),
                  row["group"].get<std::string>().c_str(), kind.c_str(),
                  row["help"].get<std::string>().c_str());
    }
  });
}

}  // namespace boldray::cli
