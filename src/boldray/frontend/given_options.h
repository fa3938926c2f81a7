#pragma once
// Inside boldray::frontend: the options an option struct holds other than at their defaults, as
// the schema writes them (command_line.cpp), for the scene files (scene_file.cpp).

#include <set>
#include <string>
#include <vector>

#include "boldray/frontend/command_line.h"

namespace boldray::frontend {

/// An option given other than at its default, with its occurrences' words.
struct GivenOption {
  std::string name;  ///< "--name"
  std::string type;  ///< the table's: flag, number, text, list, ...
  bool repeated = false;
  std::vector<std::vector<std::string>> occurrences;
};

std::vector<GivenOption> givenOptions(const engine::LoadOptions& options);
std::vector<GivenOption> givenOptions(const PictureOptions& options);
std::vector<GivenOption> givenOptions(const FurnitureOptions& options);

/// The names (without "--") of the load, picture and furniture options that may be given again.
const std::set<std::string>& repeatedOptionNames();

}  // namespace boldray::frontend
