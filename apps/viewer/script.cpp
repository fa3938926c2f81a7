#include "script.h"

#include <fstream>
#include <sstream>

#include "boldray/util/error.h"
#include "boldray/util/parse.h"

namespace boldray::viewer {

const ScriptVerb* findScriptVerb(const std::string& name) {
  for (const ScriptVerb& v : scriptVerbs())
    if (name == v.name) return &v;
  return nullptr;
}

std::vector<ScriptCommand> parseScript(const std::string& path) {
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
    const ScriptVerb* verb = findScriptVerb(c.verb);
    const std::string where = path + ":" + std::to_string(line) + ": ";
    if (!verb) throw Error(where + "unknown action '" + c.verb + "'");
    if (c.args.size() < verb->fewest || c.args.size() > verb->most)
      throw Error(where + "'" + c.verb + "' takes " + std::to_string(verb->fewest) +
                  (verb->most != verb->fewest ? "-" + std::to_string(verb->most) : "") +
                  " arguments: " + verb->usage);
    commands.push_back(std::move(c));
  }
  return commands;
}

double numberArg(const ScriptCommand& c, std::size_t index) {
  const std::string& text = c.args.at(index);
  const std::optional<double> value = parseNumber(text);
  if (!value)
    throw Error("script line " + std::to_string(c.line) + ": '" + text + "' is not a number");
  return *value;
}

}  // namespace boldray::viewer
