#include "boldray/frontend/command_line.h"

#include <CLI/CLI.hpp>
#include <map>
#include <set>

namespace boldray::frontend {
namespace {

/// CLI11's choices of an engine enum.
template <typename Enum>
std::map<std::string, Enum> choices(const engine::NamedValues<Enum>& names) {
  return {names.begin(), names.end()};
}

/// The choices as the help shows them: "header|fit".
template <typename Enum>
std::string choiceText(const engine::NamedValues<Enum>& names) {
  std::string text;
  for (const auto& entry : names) text += (text.empty() ? "" : "|") + entry.first;
  return text;
}

}  // namespace

void addLoadOptions(CLI::App& cmd, engine::LoadOptions& o, bool anatomyRequired) {
  auto* anat = cmd.add_option("--anat", o.anatPath,
                              "Structural (anatomical) NIfTI file: .nii, .nii.gz, .hdr/.img");
  if (anatomyRequired) anat->required();
  cmd.add_option("--func", o.funcPath, "Functional NIfTI file: 4D BOLD run (or a 3D map)");
  cmd.add_option("--storage", o.storage,
                 "How time points are held: preload (all converted at load) or ondemand")
      ->transform(CLI::CheckedTransformer(choices(engine::storageNames())))
      ->option_text(choiceText(engine::storageNames()));
  cmd.add_option("--align", o.align,
                 "World alignment: header (sform/qform, default) or fit (the paper's: stretch the "
                 "functional box onto the anatomy's)")
      ->transform(CLI::CheckedTransformer(choices(engine::alignmentNames())))
      ->option_text(choiceText(engine::alignmentNames()));
  cmd.add_option("--max-memory", o.maxMemoryGiB,
                 "Largest voxel data to hold, in GiB: a larger anatomy is refused, a larger run is "
                 "held on demand")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--cache-mb", o.cacheMb,
                 "On demand: MB of converted time points kept (default 64; at least one)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--difference-volumes", o.differenceVolumes,
               "Precompute activity volumes (current - baseline) for every time point at load");
  cmd.add_option("--baseline", o.baselineVolumes,
                 "Baseline = mean of the first N time points (default 1: the paper's first volume)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--blocks", o.blocks,
                 "Baseline = mean of the rest blocks of a block design REST,TASK[,OFFSET] in "
                 "seconds (rest first)")
      ->delimiter(',')
      ->expected(2, 3);
  cmd.add_option("--events", o.eventsPath,
                 "Baseline = mean of the volumes outside the events of a BIDS events.tsv "
                 "(onset, duration)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--opacity-from", o.opacityMapPath,
                 "Dual coding: the activity's opacity from this map's magnitude (e.g. a z map; "
                 "see --opacity-range) while colour shows the activity")
      ->check(CLI::ExistingFile);
  cmd.add_option("--tr", o.repetitionTimeSeconds,
                 "Seconds between time points, instead of the header's (pixdim[4])")
      ->check(CLI::Range(1e-3, 1e4));
  cmd.add_option("--hrf-lag", o.hrfLagSeconds,
                 "Seconds after a task block or event before volumes count as rest again")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--rolling", o.activity.rollingWindow,
                 "Baseline = mean of the W volumes before each time point")
      ->check(CLI::PositiveNumber)
      ->each([&o](const std::string&) { o.activity.baseline = BaselineKind::Rolling; });
  cmd.add_option("--measure", o.activity.measure,
                 "Activity: difference (value - baseline, the paper), percent (signal change) or "
                 "zscore (against the baseline volumes' standard deviation)")
      ->transform(CLI::CheckedTransformer(choices(engine::measureNames())))
      ->option_text(choiceText(engine::measureNames()));
  cmd.add_option("--smooth-time", o.activity.smoothing,
                 "Temporal smoothing of every voxel: none, moving (average) or gaussian")
      ->transform(CLI::CheckedTransformer(choices(engine::smoothingNames())))
      ->option_text(choiceText(engine::smoothingNames()));
  cmd.add_option("--smooth-width", o.activity.smoothingWidth,
                 "Width of the temporal smoothing in volumes (moving: window; gaussian: FWHM)")
      ->check(CLI::Range(0.5, 1000.0));
  cmd.add_option("--cluster-size", o.clusters.minVoxels,
                 "Drop supra-threshold clusters smaller than K functional voxels")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--cluster-connectivity", o.clusters.connectivity,
                 "Neighbours of a cluster voxel: 6 (faces), 18 (edges) or 26 (corners)")
      ->check(CLI::IsMember({6, 18, 26}));
  cmd.add_flag("--cluster-run", o.clusters.wholeRun,
               "Judge cluster sizes on the whole run (the union over time), not per time point");
}

void addAppearanceOptions(CLI::App& cmd, engine::AppearanceOptions& o) {
  cmd.add_option("--window", o.window,
                 "Anatomy intensity window MIN,MAX (default: header cal_min/cal_max, else "
                 "2nd-99.8th percentile of non-zero voxels)")
      ->delimiter(',');
  cmd.add_option("--cmap", o.anatomyColormap, "Anatomy colour map (data/colormaps/NAME.json)");
  cmd.add_option("--func-cmap", o.functionalColormap,
                 "Colour map of positive activation over its normalized magnitude");
  cmd.add_option("--neg-cmap", o.negativeColormap,
                 "Colour map of negative activation; none: one map over |activity| (the paper)");
  cmd.add_option("--threshold", o.threshold,
                 "Positive activity below this shows nothing (default: 3.5 x the robust noise "
                 "sigma; 3.1 for a statistical map)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--neg-threshold", o.negativeThreshold,
                 "Negative activity above -T shows nothing (default: --threshold)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--threshold-mode", o.thresholdMode,
                 "hard: nothing below the threshold shows; transparent: activity below it fades "
                 "out smoothly (highlight, don't hide)")
      ->transform(CLI::CheckedTransformer(choices(engine::thresholdModeNames())))
      ->option_text(choiceText(engine::thresholdModeNames()));
  cmd.add_option("--transparent-floor", o.transparentFloor,
                 "Transparent thresholds: the fraction of the threshold where opacity reaches 0 "
                 "(default 0.5)")
      ->check(CLI::Range(0.0, 0.99));
  cmd.add_option("--opacity-range", o.opacityRange,
                 "With --opacity-from: |map| at zero and at full opacity LOW,HIGH (default "
                 "0,3.1)")
      ->delimiter(',');
  cmd.add_option("--sign", o.sign, "Activation shown: both, positive or negative")
      ->transform(CLI::CheckedTransformer(choices(engine::activitySignNames())))
      ->option_text(choiceText(engine::activitySignNames()));
  cmd.add_option("--func-render", o.projection,
                 "Activation layer: composite (sample by sample) or mip (maximum intensity "
                 "projection, drawn over the anatomy)")
      ->transform(CLI::CheckedTransformer(choices(engine::projectionNames())))
      ->option_text(choiceText(engine::projectionNames()));
  cmd.add_option("--max-activity", o.maxActivity,
                 "|activity| shown at full colour (default: 99.95th percentile)")
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--shading", o.shading,
               "Gradient shading of the anatomy (headlight; central differences)");
  cmd.add_option("--opacity", o.anatomyOpacity, "Anatomy peak opacity per voxel step")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--func-opacity", o.functionalOpacity,
                 "Activation opacity per voxel step at full magnitude")
      ->check(CLI::Range(0.0, 1.0));
}

void addViewOptions(CLI::App& cmd, CliViewOptions& o) {
  cmd.add_option("--size", o.size, "Image size WIDTHxHEIGHT");
  cmd.add_option("--azimuth", o.view.azimuthDeg,
                 "Degrees about the superior axis (0: from anterior, 90: from the right)");
  cmd.add_option("--elevation", o.view.elevationDeg, "Degrees above the axial plane")
      ->check(CLI::Range(-89.9, 89.9));
  cmd.add_option("--zoom", o.view.zoom, "Zoom factor (>1 closer)")->check(CLI::PositiveNumber);
  cmd.add_option("--pan", o.panMm, "Pan RIGHT,UP in mm")->delimiter(',');
  cmd.add_option("--step", o.view.stepVoxels,
                 "Sampling step in voxels of the anatomy's smallest spacing")
      ->check(CLI::Range(0.05, 16.0));
  cmd.add_option("--terminate-at", o.view.terminateAt,
                 "Early ray termination opacity (1 = the paper's)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_flag(
      "--no-opacity-correction", o.noOpacityCorrection,
      "Do not correct opacity for the step size (reproduces the paper's lighter 2-voxel images)");
  cmd.add_option("--background", o.background, "Background colour R,G,B in 0..1")
      ->delimiter(',')
      ->expected(3);
  cmd.add_option("--clip", o.clipPlanes,
                 "Clip plane NX,NY,NZ,D in world mm: removes the points with N.p > D (up to 3)")
      ->delimiter(',')
      ->expected(4)
      ->take_all()
      ->allow_extra_args(false);
  cmd.add_flag("--cutaway", o.view.cutaway,
               "Remove only where every clip plane removes (a wedge or corner cut out)");
  // Not checked here: the engine's registry names the known backends in its error.
  cmd.add_option(
      "--renderer", o.view.renderer,
      "Backend: auto (default: gpu where EGL lists a GPU, else fast), fast (SIMD, empty-space "
      "skipping), reference (the scalar oracle), gpu (OpenGL 4.5)");
  cmd.add_option("--gpu-memory", o.view.gpuMemoryMb,
                 "GPU backend: MB of GPU memory for time points kept resident (the rest stream)")
      ->check(CLI::NonNegativeNumber);
}

void addShotOptions(CLI::App& cmd, ShotOptions& o) {
  cmd.add_option(
         "--mode", o.mode,
         "structural, functional or combined (default: combined with --func, else structural)")
      ->transform(CLI::CheckedTransformer(choices(engine::renderModeNames())))
      ->option_text(choiceText(engine::renderModeNames()));
  cmd.add_option("--time", o.time,
                 "Time point, 0-based (default: the most active one); a fraction such as 10.5 "
                 "interpolates between its neighbours");
}

namespace {

/// Parses `words` with `app`'s options (CLI11 clears what an earlier parse left first).
void parseWith(CLI::App& app, const std::vector<std::string>& words) {
  std::vector<std::string> reversed(words.rbegin(), words.rend());  // CLI11 takes them so
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
}

/// Parses `words` with the options `add` puts on a fresh CLI11 app.
template <typename Add>
void parseWords(const std::vector<std::string>& words, Add&& add) {
  CLI::App app{"boldray"};
  add(app);
  parseWith(app, words);
}

}  // namespace

engine::LoadOptions parseLoadWords(const std::vector<std::string>& words) {
  engine::LoadOptions o;
  parseWords(words, [&](CLI::App& app) { addLoadOptions(app, o, false); });
  return o;
}

PictureOptions parsePictureWords(const std::vector<std::string>& words) {
  return PictureWordsParser().parse(words);
}

struct PictureWordsParser::Parser {
  CLI::App app{"boldray"};
  PictureOptions options;  ///< what the app's options write to
};

PictureWordsParser::PictureWordsParser() : parser_(std::make_unique<Parser>()) {
  addAppearanceOptions(parser_->app, parser_->options.appearance);
  addViewOptions(parser_->app, parser_->options.view);
  addShotOptions(parser_->app, parser_->options.shot);
}

PictureWordsParser::~PictureWordsParser() = default;

PictureOptions PictureWordsParser::parse(const std::vector<std::string>& words) {
  parser_->options = PictureOptions{};  // CLI11 writes only the options that are given
  parseWith(parser_->app, words);
  return parser_->options;
}

namespace {

template <typename Add>
std::vector<std::string> optionNames(Add&& add) {
  CLI::App app{"boldray"};
  add(app);
  std::vector<std::string> names;
  for (const CLI::Option* option : app.get_options())
    for (const std::string& name : option->get_lnames())
      if (name != "help") names.push_back(name);
  return names;
}

}  // namespace

std::vector<std::string> loadOptionNames() {
  engine::LoadOptions o;
  return optionNames([&](CLI::App& app) { addLoadOptions(app, o, false); });
}

std::vector<std::string> pictureOptionNames() {
  PictureOptions o;
  return optionNames([&](CLI::App& app) {
    addAppearanceOptions(app, o.appearance);
    addViewOptions(app, o.view);
    addShotOptions(app, o.shot);
  });
}

void splitRenderWords(const std::vector<std::string>& arguments,
                      std::vector<std::string>& loadWords, std::vector<std::string>& pictureWords) {
  const std::vector<std::string> loads = loadOptionNames();
  const std::vector<std::string> pictures = pictureOptionNames();
  const std::set<std::string> loadNames(loads.begin(), loads.end());
  const std::set<std::string> pictureNames(pictures.begin(), pictures.end());
  std::vector<std::string>* into = nullptr;
  for (const std::string& argument : arguments) {
    if (argument.rfind("--", 0) == 0 && argument.size() > 2) {
      const std::size_t equals = argument.find('=');
      const std::string name =
          argument.substr(2, equals == std::string::npos ? equals : equals - 2);
      into = loadNames.count(name) && name != "anat" && name != "func" ? &loadWords
             : pictureNames.count(name)                                ? &pictureWords
                                                                       : nullptr;
      if (into) into->push_back("--" + name);
      if (into && equals != std::string::npos) into->push_back(argument.substr(equals + 1));
    } else if (argument.rfind("-", 0) == 0 && argument.size() == 2) {
      into = nullptr;  // a short option: the command's own (-o)
    } else if (into) {
      into->push_back(argument);
    }
  }
}

engine::ViewOptions CliViewOptions::resolve() const {
  engine::ViewOptions v = view;
  std::tie(v.width, v.height) = engine::parseSize(size);
  if (panMm) std::tie(v.panRightMm, v.panUpMm) = *panMm;
  if (background)
    v.background = {static_cast<float>(background->at(0)), static_cast<float>(background->at(1)),
                    static_cast<float>(background->at(2))};
  for (const std::vector<double>& c : clipPlanes)
    v.clipPlanes.push_back({{c.at(0), c.at(1), c.at(2)}, c.at(3)});
  v.opacityCorrection = !noOpacityCorrection;
  return v;
}

}  // namespace boldray::frontend
