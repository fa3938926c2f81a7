#include "script.h"

#include <fstream>
#include <map>
#include <sstream>

#include "boldray/util/error.h"

namespace boldray::viewer {

std::vector<ScriptCommand> parseScript(const std::string& path) {
  // verb → {fewest, most} arguments
  static const std::map<std::string, std::pair<std::size_t, std::size_t>> kVerbs = {
      {"load", {1, 1}},         {"load-anat", {1, 1}},  {"load-func", {1, 1}},
      {"mode", {1, 1}},         {"time", {1, 1}},       {"play", {0, 0}},
      {"pause", {0, 0}},        {"drag", {2, 3}},       {"wheel", {1, 1}},
      {"reset-camera", {0, 0}}, {"click-view", {2, 2}}, {"click-slice", {3, 3}},
      {"crosshair", {3, 3}},    {"threshold", {1, 1}},  {"step", {1, 1}},
      {"wait", {1, 1}},         {"screenshot", {1, 1}}, {"save-view", {1, 1}},
      {"state", {1, 1}},        {"speed", {1, 1}},      {"drop", {1, 2}},
      {"mip", {1, 1}},          {"clip", {1, 3}},       {"cutaway", {1, 1}},
      {"movie", {2, 3}},        {"shading", {1, 1}},    {"renderer", {1, 1}},
      {"transparent", {1, 2}},  {"atlas", {1, 1}},      {"cluster", {1, 1}},
      {"quit", {0, 0}}};
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the script");
  std::vector<ScriptCommand> commands;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream words(text);
    ScriptCommand c;
    c.line = line;
    if (!(words >> c.verb)) continue;
    for (std::string w; words >> w;) c.args.push_back(w);
    const auto verb = kVerbs.find(c.verb);
    const std::string where = path + ":" + std::to_string(line) + ": ";
    if (verb == kVerbs.end()) throw Error(where + "unknown action '" + c.verb + "'");
    if (c.args.size() < verb->second.first || c.args.size() > verb->second.second)
      throw Error(where + "'" + c.verb + "' takes " + std::to_string(verb->second.first) +
                  (verb->second.second != verb->second.first
                       ? "-" + std::to_string(verb->second.second)
                       : "") +
                  " arguments");
    commands.push_back(std::move(c));
  }
  return commands;
}

double numberArg(const ScriptCommand& c, std::size_t index) {
  const std::string& text = c.args.at(index);
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw Error("script line " + std::to_string(c.line) + ": '" + text + "' is not a number");
  return value;
}

}  // namespace boldray::viewer
