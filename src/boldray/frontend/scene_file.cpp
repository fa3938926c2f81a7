// Scene files (command_line.h's sceneJson, sceneWords, withScene): a picture's options without
// its data, as JSON, written from the option structs by the schema's writers and read back as
// the command line's words.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "boldray/frontend/command_line.h"
#include "boldray/frontend/given_options.h"
#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"
#include "boldray/util/parse.h"

namespace boldray::frontend {

namespace {

/// The options that name a study's files: a scene leaves them out, to be given with it.
bool isDataPath(const std::string& name) {
  static const std::set<std::string> paths{"--anat",         "--func",      "--events",
                                           "--opacity-from", "--confounds", "--mask"};
  return paths.count(name) > 0;
}

void addSceneEntries(nlohmann::ordered_json& entries, const std::vector<GivenOption>& options) {
  for (const GivenOption& option : options) {
    if (isDataPath(option.name)) continue;
    auto valueOf = [](const std::vector<std::string>& words) {
      return words.size() == 1 ? nlohmann::ordered_json(words[0]) : nlohmann::ordered_json(words);
    };
    const std::string key = option.name.substr(2);
    if (option.type == "flag") {
      entries[key] = true;
    } else if (option.repeated) {
      entries[key] = nlohmann::ordered_json::array();
      for (const auto& words : option.occurrences) entries[key].push_back(valueOf(words));
    } else if (!option.occurrences.empty()) {
      entries[key] = valueOf(option.occurrences[0]);
    }
  }
}

}  // namespace

void addSceneOptions(CLI::App& cmd, SceneOptions& options) {
  cmd.add_option("--scene", options.scene,
                 "Take the options of a scene file (--save-scene) that this command has; the "
                 "command line's own win, and the data files are the command line's")
      ->check(CLI::ExistingFile);
  cmd.add_option("--save-scene", options.saveScene,
                 "Write this picture's options (not its data files) to a JSON scene file, to draw "
                 "it again (--scene), on this data or other");
}

std::string sceneJson(const engine::LoadOptions& load, const PictureOptions& picture,
                      const FurnitureOptions& furniture,
                      const std::vector<std::pair<std::string, std::string>>& more) {
  nlohmann::ordered_json entries = nlohmann::ordered_json::object();
  addSceneEntries(entries, givenOptions(load));
  addSceneEntries(entries, givenOptions(picture));
  addSceneEntries(entries, givenOptions(furniture));
  for (const auto& [name, value] : more)  // "": a flag given
    entries[name] = value.empty() ? nlohmann::ordered_json(true) : nlohmann::ordered_json(value);
  nlohmann::ordered_json scene = {{"boldray", "scene"}, {"version", 1}, {"options", entries}};
  return scene.dump(1) + "\n";
}

void writeScene(const std::string& path, const engine::LoadOptions& load,
                const PictureOptions& picture, const FurnitureOptions& furniture,
                const std::vector<std::pair<std::string, std::string>>& more) {
  io::writeFileAtomically(path, sceneJson(load, picture, furniture, more));
}

std::vector<std::string> sceneWords(const std::string& path,
                                    const std::function<bool(const std::string&)>& known) {
  std::ifstream in(path);
  if (!in) throwFileError(path, "", "cannot open the scene file");
  nlohmann::json scene;
  try {
    scene = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    // Its position, not its message: that quotes the bytes read, which need not be text.
    throwFileError(path, "",
                   "not a scene file: not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::exception& e) {  // a number out of range, say
    throwFileError(
        path, "",
        "not a scene file: not valid JSON (nlohmann::json error " + std::to_string(e.id) + ")");
  }
  if (!scene.is_object() || !scene.contains("boldray") || scene["boldray"] != "scene")
    throwFileError(path, "boldray", "not a boldray scene (\"boldray\": \"scene\" missing)");
  if (!scene.contains("version") || scene["version"] != 1)
    throwFileError(path, "version", "this boldray reads scenes of version 1");
  if (!scene.contains("options") || !scene["options"].is_object())
    throwFileError(path, "options", "missing or not an object of option names and values");
  std::vector<std::string> words;
  auto wordsOfValue = [&](const std::string& key, const nlohmann::json& value) {
    if (value.is_string()) return std::vector<std::string>{value.get<std::string>()};
    if (value.is_number()) return std::vector<std::string>{numberText(value.get<double>())};
    if (value.is_array()) {
      std::vector<std::string> out;
      for (const auto& v : value) {
        if (!v.is_string() && !v.is_number())
          throwFileError(path, "options." + key, "values must be text or numbers");
        out.push_back(v.is_string() ? v.get<std::string>() : numberText(v.get<double>()));
      }
      return out;
    }
    throwFileError(path, "options." + key, "must be text, a number, a list, or true");
  };
  for (const auto& [key, value] : scene["options"].items()) {
    if (!known(key)) continue;  // another command's (a figure's layout, say)
    if (value.is_boolean()) {
      if (value.get<bool>()) words.push_back("--" + key);
      continue;
    }
    // A list is an option given again (an overlay each) unless its items are one option's words.
    const bool again = value.is_array() && std::any_of(value.begin(), value.end(),
                                                       [](auto& v) { return v.is_array(); });
    if (value.is_array() && (again || repeatedOptionNames().count(key))) {
      for (const auto& occurrence : value) {
        words.push_back("--" + key);
        for (std::string& w : wordsOfValue(key, occurrence)) words.push_back(std::move(w));
      }
      continue;
    }
    words.push_back("--" + key);
    for (std::string& w : wordsOfValue(key, value)) words.push_back(std::move(w));
  }
  return words;
}

std::vector<std::string> withScene(const std::vector<std::string>& arguments,
                                   const std::function<bool(const std::string&)>& known) {
  std::string path;
  std::set<std::string> given;  // the command line's own options, which win
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const std::string& a = arguments[i];
    if (a.rfind("--", 0) != 0) continue;
    const std::size_t equals = a.find('=');
    const std::string name = a.substr(2, equals == std::string::npos ? equals : equals - 2);
    given.insert(name);
    if (name == "scene")
      path = equals != std::string::npos ? a.substr(equals + 1)
             : i + 1 < arguments.size()  ? arguments[i + 1]
                                         : "";
  }
  if (path.empty()) return arguments;
  std::vector<std::string> words;
  std::string current;
  bool keep = false;
  for (std::string& w : sceneWords(path, known)) {
    if (w.rfind("--", 0) == 0) current = w.substr(2), keep = !given.count(current);
    if (keep) words.push_back(std::move(w));
  }
  words.insert(words.end(), arguments.begin(), arguments.end());
  return words;
}

}  // namespace boldray::frontend
