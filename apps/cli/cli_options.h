#pragma once
// The engine's option structs as command-line options (CLI11): the one place that names them
// for the shell. Every command that loads, looks or views takes the same options.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "boldray/engine/options.h"

namespace CLI {
class App;
}

namespace boldray::cli {

/// The view options as the shell gives them; `resolve` makes the engine's ViewOptions.
struct CliViewOptions {
  engine::ViewOptions view;
  std::string size = "512x512";
  std::optional<std::pair<double, double>> panMm;  ///< RIGHT,UP
  std::optional<std::vector<double>> background;   ///< R,G,B in 0..1
  std::vector<std::vector<double>> clipPlanes;     ///< NX,NY,NZ,D each (world mm)
  bool noOpacityCorrection = false;

  engine::ViewOptions resolve() const;
};

void addLoadOptions(CLI::App& cmd, engine::LoadOptions& options, bool anatomyRequired);
void addAppearanceOptions(CLI::App& cmd, engine::AppearanceOptions& options);
void addViewOptions(CLI::App& cmd, CliViewOptions& options);

}  // namespace boldray::cli
