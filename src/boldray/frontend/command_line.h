#pragma once
// The engine's option structs as command-line words (CLI11): the one place that names them. The
// CLI's commands add them to their subcommands; the Python module parses its keywords through
// the same words, so both accept the same options with the same checks and messages. Not part
// of libboldray (whose interface is the standard library only): front ends link it.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "boldray/engine/options.h"

namespace CLI {
class App;
}
namespace boldray::engine {
struct FollowOptions;
}

namespace boldray::frontend {

/// The view options as the shell gives them; `resolve` makes the engine's ViewOptions.
struct CliViewOptions {
  engine::ViewOptions view;
  std::string size = "512x512";
  std::optional<std::pair<double, double>> panMm;  ///< RIGHT,UP
  std::optional<std::vector<double>> background;   ///< R,G,B in 0..1
  std::vector<std::vector<double>> clipPlanes;     ///< NX,NY,NZ,D each (world mm)
  bool noOpacityCorrection = false;

  engine::ViewOptions resolve() const;
  /// The shell's form of `view` (resolve() gives it back).
  static CliViewOptions from(const engine::ViewOptions& view);
  bool operator==(const CliViewOptions&) const = default;
};

/// Which picture of a study: the mode and the time point (both defaulted from the data).
struct ShotOptions {
  std::optional<RenderMode> mode;
  std::optional<double> time;
  bool operator==(const ShotOptions&) const = default;
};

/// A picture's furniture (figure/furniture.h), as `render` takes it.
struct FurnitureOptions {
  bool colorbar = false;           ///< a colour bar per layer shown
  bool orientationLabels = false;  ///< the anatomical direction at each edge
  bool scaleBar = false;           ///< a scale bar, `scaleBarMm` long (default: a round length)
  std::optional<double> scaleBarMm;
  double dpi = 0;  ///< recorded in a PNG; a pixel's size on an SVG or PDF page (0: 96)
  bool any() const { return colorbar || orientationLabels || scaleBar || scaleBarMm; }
  bool operator==(const FurnitureOptions&) const = default;
};

void addLoadOptions(CLI::App& cmd, engine::LoadOptions& options, bool anatomyRequired);
/// The model's options (part of the load options; `boldray glm` takes them on their own).
void addModelOptions(CLI::App& cmd, engine::ModelOptions& options);
void addAppearanceOptions(CLI::App& cmd, engine::AppearanceOptions& options);
void addViewOptions(CLI::App& cmd, CliViewOptions& options);
void addShotOptions(CLI::App& cmd, ShotOptions& options);
/// A live run's options (engine/live_run.h): --follow DIR, --follow-timeout, --realign-to,
/// --fd-limit, --motion-confounds, --ar-every (frontend/follow_options.cpp).
void addFollowOptions(CLI::App& cmd, engine::FollowOptions& options);
void addFurnitureOptions(CLI::App& cmd, FurnitureOptions& options);

/// Parses `words` (e.g. {"--baseline", "10"}) as the load options of `boldray render`, without
/// the file options. Throws Error with CLI11's message for a bad word or value.
engine::LoadOptions parseLoadWords(const std::vector<std::string>& words);

/// The appearance, view and shot options of `boldray render`, parsed from words.
struct PictureOptions {
  engine::AppearanceOptions appearance;
  CliViewOptions view;
  ShotOptions shot;
  bool operator==(const PictureOptions&) const = default;
};
PictureOptions parsePictureWords(const std::vector<std::string>& words);

/// parsePictureWords with its CLI11 parser made once, for a front end that parses a picture's
/// words every frame (the web page, where making the parser again took 0.45 ms a frame).
class PictureWordsParser {
 public:
  PictureWordsParser();
  ~PictureWordsParser();
  PictureOptions parse(const std::vector<std::string>& words);

 private:
  struct Parser;
  std::unique_ptr<Parser> parser_;
};

/// A command's words as the shell gave them (options only, no positionals), split into the load
/// words and the picture words of `boldray render` — without the files (--anat, --func) and
/// without options of neither kind (the command's own, with their values).
void splitRenderWords(const std::vector<std::string>& arguments,
                      std::vector<std::string>& loadWords, std::vector<std::string>& pictureWords);

/// The long names (without "--") that parseLoadWords and parsePictureWords take.
std::vector<std::string> loadOptionNames();
std::vector<std::string> pictureOptionNames();

/// The words that parse back into `options` (parseLoadWords, parsePictureWords): each option
/// whose value differs from its default, in the table's order, the files (--anat, --func)
/// included. The one writer of options as words: the viewer's copied command, the Python
/// keywords and the web page's words come from here.
std::vector<std::string> optionsToWords(const engine::LoadOptions& options);
std::vector<std::string> optionsToWords(const PictureOptions& options);

/// A scene file: the command line's --scene FILE and --save-scene FILE (render, figure, export,
/// view, clusters).
struct SceneOptions {
  std::string scene, saveScene;
};
void addSceneOptions(CLI::App& cmd, SceneOptions& options);

/// A scene file's text: every option of `load`, `picture` and `furniture` that is not at its
/// default, but the data files (--anat, --func, --events, --opacity-from, --confounds, --mask),
/// and `more` (a command's own: a figure's layout and title; an empty value a flag), as JSON:
///   {"boldray": "scene", "version": 1, "options": {"threshold": "3.1", "colorbar": true,
///    "overlay": ["zstat1.nii.gz:cmap=viridis"], ...}}
/// (values as the command line's words; a flag true; an option given again, a list).
std::string sceneJson(const engine::LoadOptions& load, const PictureOptions& picture,
                      const FurnitureOptions& furniture,
                      const std::vector<std::pair<std::string, std::string>>& more = {});
/// The same written to `path` (atomically).
void writeScene(const std::string& path, const engine::LoadOptions& load,
                const PictureOptions& picture, const FurnitureOptions& furniture,
                const std::vector<std::pair<std::string, std::string>>& more = {});
/// The words of scene file `path`'s options that `known(name)` says a command has (others are
/// another command's, and skipped). Throws Error naming the file and the field.
std::vector<std::string> sceneWords(const std::string& path,
                                    const std::function<bool(const std::string&)>& known);
/// `arguments` (a command's words) with the options of the scene file their --scene names put
/// first, but those the arguments give themselves (theirs win); unchanged without --scene.
std::vector<std::string> withScene(const std::vector<std::string>& arguments,
                                   const std::function<bool(const std::string&)>& known);

/// The option table as JSON (`boldray options --json`): for each option of the load and the
/// picture groups its name, group, type (flag, number, integer, text, size, choice, pair, list),
/// default, choices, how many values it takes, whether it may be given again, and its help.
std::string optionTableJson();

/// Keyword options (name with '_' or '-', value as text; "" for a flag given; several values
/// for an option given again) as the words they stand for, checked against the table: an
/// unknown name is an Error naming the known ones (Python's keywords).
struct Keyword {
  std::string name;
  std::vector<std::string> values;  ///< one value a time the option is given; {} for a flag
};
std::vector<std::string> keywordsToWords(const std::vector<Keyword>& keywords, bool load,
                                         const std::string& what);

}  // namespace boldray::frontend
