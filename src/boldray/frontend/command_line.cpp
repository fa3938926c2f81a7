#include "boldray/frontend/command_line.h"

#include "boldray/frontend/given_options.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>

#include "boldray/engine/overlays.h"
#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"
#include "boldray/util/parse.h"

namespace boldray::frontend {

/// Each option's words again, from the field it parses into: what optionsToWords writes.
struct OptionWriter {
  std::string name;  ///< "--name"
  std::string type;  ///< flag, number, integer, text, size, choice, pair, list
  std::vector<std::string> choices;
  bool repeated = false;  ///< may be given again (one value list each time)
  /// The value words of each time the option is given (a flag: one empty list; not given:
  /// none).
  std::function<std::vector<std::vector<std::string>>()> given;
};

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

std::string valueText(double v) {
  return numberText(v);
}
std::string valueText(int v) {
  return std::to_string(v);
}
std::string valueText(const std::string& v) {
  return v;
}
template <typename T>
std::string joined(const std::vector<T>& values) {
  std::string text;
  for (const T& v : values) text += (text.empty() ? "" : ",") + valueText(v);
  return text;
}

using Given = std::vector<std::vector<std::string>>;

/// The options of one kind put on a CLI11 app, each with its writer: the one table of the
/// options, parsed one way and written the other.
struct Schema {
  CLI::App& app;
  std::vector<OptionWriter>* writers = nullptr;  ///< null: parsing only

  void write(const std::string& name, const std::string& type, std::function<Given()> given,
             std::vector<std::string> choiceNames = {}, bool repeated = false) {
    if (writers)
      writers->push_back({name, type, std::move(choiceNames), repeated, std::move(given)});
  }
  template <typename T>
  static std::string typeOf() {
    if constexpr (std::is_same_v<T, std::string>) return "text";
    if constexpr (std::is_integral_v<T>) return "integer";
    return "number";
  }
  template <typename Enum>
  static std::vector<std::string> namesOf(const engine::NamedValues<Enum>& names) {
    std::vector<std::string> out;
    for (const auto& entry : names) out.push_back(entry.first);
    return out;
  }

  /// A value option (a number, a path, a word); `type` names a text's form (size: WxH).
  template <typename T>
  CLI::Option* value(const std::string& name, T& field, const std::string& help,
                     const std::string& type = typeOf<T>()) {
    write(name, type, [&field] { return Given{{valueText(field)}}; });
    return app.add_option(name, field, help);
  }
  /// An optional value: written only when it has one.
  template <typename T>
  CLI::Option* value(const std::string& name, std::optional<T>& field, const std::string& help) {
    write(name, typeOf<T>(), [&field] { return field ? Given{{valueText(*field)}} : Given{}; });
    return app.add_option(name, field, help);
  }
  /// A pair given as A,B.
  CLI::Option* pair(const std::string& name, std::optional<std::pair<double, double>>& field,
                    const std::string& help) {
    write(name, "pair", [&field] {
      return field ? Given{{numberText(field->first) + "," + numberText(field->second)}} : Given{};
    });
    return app.add_option(name, field, help)->delimiter(',');
  }
  /// A list given as A,B,C.
  template <typename T>
  CLI::Option* list(const std::string& name, T& field, const std::string& help) {
    write(name, "list", [&field] {
      if constexpr (std::is_same_v<T, std::vector<double>>)
        return field.empty() ? Given{} : Given{{joined(field)}};
      else
        return field ? Given{{joined(*field)}} : Given{};
    });
    return app.add_option(name, field, help)->delimiter(',');
  }
  /// One of an enum's names.
  template <typename Enum>
  CLI::Option* choice(const std::string& name, Enum& field, const engine::NamedValues<Enum>& names,
                      const std::string& help) {
    write(
        name, "choice", [&field, &names] { return Given{{engine::nameOf(names, field)}}; },
        namesOf(names));
    return app.add_option(name, field, help)
        ->transform(CLI::CheckedTransformer(choices(names)))
        ->option_text(choiceText(names));
  }
  template <typename Enum>
  CLI::Option* choice(const std::string& name, std::optional<Enum>& field,
                      const engine::NamedValues<Enum>& names, const std::string& help) {
    write(
        name, "choice",
        [&field, &names] { return field ? Given{{engine::nameOf(names, *field)}} : Given{}; },
        namesOf(names));
    return app.add_option(name, field, help)
        ->transform(CLI::CheckedTransformer(choices(names)))
        ->option_text(choiceText(names));
  }
  CLI::Option* flag(const std::string& name, bool& field, const std::string& help) {
    write(name, "flag", [&field] { return field ? Given{{}} : Given{}; });
    return app.add_flag(name, field, help);
  }
};

void addModel(Schema& s, engine::ModelOptions& o) {
  s.value("--confounds", o.confoundsPath,
          "Model: a confounds TSV (fMRIPrep's desc-confounds_timeseries.tsv); n/a cells take the "
          "column's mean")
      ->check(CLI::ExistingFile);
  s.app
      .add_option("--confound-columns", o.confoundColumns,
                  "Model: the confounds' columns, names or the presets motion6 (default) and "
                  "motion24")
      ->delimiter(',');
  s.write("--confound-columns", "list", [&o] { return Given{{joined(o.confoundColumns)}}; });
  s.choice("--hrf", o.design.hrf, engine::hrfModelNames(),
           "Model: the HRF (spm, as SPM's canonical; +derivative, +dispersion; glover)");
  s.choice("--drift", o.design.drift, engine::driftModelNames(),
           "Model: drift regressors, cosine (up to --high-pass), polynomial or none");
  s.value("--high-pass", o.design.highPassHz,
          "Model: the cosine drift's cutoff in Hz (default 1/128, as SPM and nilearn)")
      ->check(CLI::PositiveNumber);
  s.value("--drift-order", o.design.driftOrder, "Model: the polynomial drift's order")
      ->check(CLI::Range(0, 10));
  s.value("--slice-time-ref", o.design.sliceTimeRef,
          "Model: where in the TR each volume was taken, 0-1 (default 0, as nilearn)")
      ->check(CLI::Range(0.0, 1.0));
  s.value("--oversampling", o.design.oversampling,
          "Model: convolution grid steps per TR (default 50, as nilearn)")
      ->check(CLI::Range(1, 1000));
  s.value("--mask", o.maskPath,
          "Model: fit the non-zero voxels of this mask (on the run's grid; default: from the "
          "run's mean)")
      ->check(CLI::ExistingFile);
  s.value("--smooth-fwhm", o.smoothFwhmMm,
          "Model: Gaussian smoothing of each volume before the fit, FWHM in mm (default 0)")
      ->check(CLI::Range(0.0, 100.0));
  s.choice("--noise-model", o.noise, engine::noiseModelChoiceNames(),
           "Model: ar1 (prewhitened, default, as nilearn) or ols");
  s.value("--ar-smooth-fwhm", o.arSmoothFwhmMm,
          "Model: the AR(1) coefficients smoothed over the mask before whitening, FWHM in mm "
          "(default 15, as fmristat; 0: each voxel's own, as nilearn)")
      ->check(CLI::Range(0.0, 100.0));
  // Given once per contrast.
  s.app.add_option("--contrast", o.contrasts,
                   "Model: a contrast over the regressors' names, such as task, faces-houses or "
                   "0.5*a+0.5*b, or an F contrast's rows joined by ; (faces;houses) (repeatable; "
                   "default: the first trial type; the first is drawn)");
  s.write(
      "--contrast", "text",
      [&o] {
        Given given;
        for (const std::string& c : o.contrasts) given.push_back({c});
        return given;
      },
      {}, true);
  s.value("--z-threshold", o.zThreshold,
          "Model: voxels shown at z above this (default 3.1, one-sided)")
      ->check(CLI::NonNegativeNumber);
  s.value("--p-threshold", o.pThreshold,
          "Model: instead, at an uncorrected one-sided p below this");
  s.value("--fdr", o.fdrQ,
          "Model: instead, at a false discovery rate below this q (Benjamini-Hochberg)");
  s.value("--bonferroni", o.bonferroniAlpha,
          "Model: instead, at a family-wise rate below this (Bonferroni over the mask's voxels)");
}

void addLoad(Schema& s, engine::LoadOptions& o, bool anatomyRequired) {
  auto* anat =
      s.value("--anat", o.anatPath, "Structural (anatomical) NIfTI file: .nii, .nii.gz, .hdr/.img");
  if (anatomyRequired) anat->required();
  s.value("--func", o.funcPath, "Functional NIfTI file: 4D BOLD run (or a 3D map)");
  s.choice("--storage", o.storage, engine::storageNames(),
           "How time points are held: preload (all converted at load) or ondemand");
  s.choice("--align", o.align, engine::alignmentNames(),
           "World alignment: header (sform/qform, default) or fit (the paper's: stretch the "
           "functional box onto the anatomy's)");
  s.value("--max-memory", o.maxMemoryGiB,
          "Largest voxel data to hold, in GiB: a larger anatomy is refused, a larger run is "
          "held on demand")
      ->check(CLI::PositiveNumber);
  s.value("--cache-mb", o.cacheMb,
          "On demand: MB of converted time points kept (default 64; at least one)")
      ->check(CLI::NonNegativeNumber);
  s.flag("--difference-volumes", o.differenceVolumes,
         "Precompute activity volumes (current - baseline) for every time point at load");
  s.value("--baseline", o.baselineVolumes,
          "Baseline = mean of the first N time points (default 1: the paper's first volume)")
      ->check(CLI::PositiveNumber);
  s.list("--blocks", o.blocks,
         "Baseline = mean of the rest blocks of a block design REST,TASK[,OFFSET] in "
         "seconds (rest first); with --glm, the model's task blocks")
      ->expected(2, 3);
  s.value("--events", o.eventsPath,
          "Baseline = mean of the volumes outside the events of a BIDS events.tsv "
          "(onset, duration); with --glm, the model's events (a regressor per trial_type)")
      ->check(CLI::ExistingFile);
  s.value("--opacity-from", o.opacityMapPath,
          "Dual coding: the activity's opacity from this map's magnitude (e.g. a z map; "
          "see --opacity-range) while colour shows the activity")
      ->check(CLI::ExistingFile);
  s.value("--tr", o.repetitionTimeSeconds,
          "Seconds between time points, instead of the header's (pixdim[4])")
      ->check(CLI::Range(1e-3, 1e4));
  s.value("--hrf-lag", o.hrfLagSeconds,
          "Seconds after a task block or event before volumes count as rest again")
      ->check(CLI::NonNegativeNumber);
  // Sets the window and the baseline kind: written when the baseline is rolling.
  s.app
      .add_option("--rolling", o.activity.rollingWindow,
                  "Baseline = mean of the W volumes before each time point")
      ->check(CLI::PositiveNumber)
      ->each([&o](const std::string&) { o.activity.baseline = BaselineKind::Rolling; });
  s.write("--rolling", "integer", [&o] {
    return o.activity.baseline == BaselineKind::Rolling
               ? Given{{valueText(o.activity.rollingWindow)}}
               : Given{};
  });
  s.choice("--measure", o.activity.measure, engine::measureNames(),
           "Activity: difference (value - baseline, the paper), percent (signal change) or "
           "zscore (against the baseline volumes' standard deviation)");
  s.choice("--smooth-time", o.activity.smoothing, engine::smoothingNames(),
           "Temporal smoothing of every voxel: none, moving (average) or gaussian");
  s.value("--smooth-width", o.activity.smoothingWidth,
          "Width of the temporal smoothing in volumes (moving: window; gaussian: FWHM)")
      ->check(CLI::Range(0.5, 1000.0));
  s.value("--cluster-size", o.clusters.minVoxels,
          "Drop supra-threshold clusters smaller than K functional voxels")
      ->check(CLI::NonNegativeNumber);
  s.value("--cluster-connectivity", o.clusters.connectivity,
          "Neighbours of a cluster voxel: 6 (faces), 18 (edges) or 26 (corners)")
      ->check(CLI::IsMember({6, 18, 26}));
  s.flag("--cluster-run", o.clusters.wholeRun,
         "Judge cluster sizes on the whole run (the union over time), not per time point");
  s.flag("--glm", o.glm,
         "Fit the run's GLM (events from --events, or --blocks) and draw it: the contrast's "
         "map, colour from its % signal change and opacity from z, thresholded (--z-threshold, "
         "--fdr, ...; --cluster-size, default: random field theory's at the data's smoothness, at "
         "least 4); over time the run cleaned of drift and confounds");
  addModel(s, o.model);
}

void addAppearance(Schema& s, engine::AppearanceOptions& o) {
  s.pair("--window", o.window,
         "Anatomy intensity window MIN,MAX (default: header cal_min/cal_max, else "
         "2nd-99.8th percentile of non-zero voxels)");
  s.value("--cmap", o.anatomyColormap, "Anatomy colour map (data/colormaps/NAME.json)");
  s.value("--func-cmap", o.functionalColormap,
          "Colour map of positive activation over its normalized magnitude");
  s.value("--neg-cmap", o.negativeColormap,
          "Colour map of negative activation; none: one map over |activity| (the paper)");
  s.value("--threshold", o.threshold,
          "Positive activity below this shows nothing (default: 3.5 x the robust noise "
          "sigma; 3.1 for a statistical map)")
      ->check(CLI::NonNegativeNumber);
  s.value("--neg-threshold", o.negativeThreshold,
          "Negative activity above -T shows nothing (default: --threshold)")
      ->check(CLI::NonNegativeNumber);
  s.choice("--threshold-mode", o.thresholdMode, engine::thresholdModeNames(),
           "hard: nothing below the threshold shows; transparent: activity below it fades "
           "out smoothly (highlight, don't hide)");
  s.value("--transparent-floor", o.transparentFloor,
          "Transparent thresholds: the fraction of the threshold where opacity reaches 0 "
          "(default 0.5)")
      ->check(CLI::Range(0.0, 0.99));
  s.pair("--opacity-range", o.opacityRange,
         "With --opacity-from: |map| at zero and at full opacity LOW,HIGH (default "
         "0,3.1)");
  s.choice("--sign", o.sign, engine::activitySignNames(),
           "Activation shown: both, positive or negative");
  s.choice("--func-render", o.projection, engine::projectionNames(),
           "Activation layer: composite (sample by sample) or mip (maximum intensity "
           "projection, drawn over the anatomy)");
  s.value("--max-activity", o.maxActivity,
          "|activity| shown at full colour (default: 99.95th percentile)")
      ->check(CLI::PositiveNumber);
  s.flag("--shading", o.shading,
         "Gradient shading of the anatomy (headlight; central differences)");
  s.value("--opacity", o.anatomyOpacity, "Anatomy peak opacity per voxel step")
      ->check(CLI::Range(0.0, 1.0));
  s.value("--func-opacity", o.functionalOpacity,
          "Activation opacity per voxel step at full magnitude")
      ->check(CLI::Range(0.0, 1.0));
  s.value("--show-through", o.showThroughMm,
          "Activation seen through an opaque anatomy (--shading --opacity 0.3): the cortex in "
          "front of activity at most DEPTH_MM below its surface is veiled, more thickly the "
          "deeper the activity lies; off (default) or DEPTH_MM")
      ->transform([](const std::string& text) { return text == "off" ? std::string("0") : text; })
      ->check(CLI::Range(0.0, 1000.0));
  // Given once per layer; each text parsed by the engine (keys named in its errors).
  s.app.add_option_function<std::vector<std::string>>(
      "--overlay",
      [&o](const std::vector<std::string>& texts) {
        o.overlays.clear();
        for (const std::string& text : texts) o.overlays.push_back(engine::parseOverlay(text));
      },
      "An overlay layer FILE[:key=value,...] over the anatomy and the run, placed by its own "
      "header (repeatable, the last on top): a 3D map (keys cmap, neg-cmap, threshold, "
      "neg-threshold, opacity, sign, threshold-mode, blend=over|add|max) or a label image "
      "(labels, or labels=NAME,NAME; outline)");
  s.write(
      "--overlay", "text",
      [&o] {
        Given given;
        for (const engine::OverlayOptions& overlay : o.overlays)
          given.push_back({engine::overlayText(overlay)});
        return given;
      },
      {}, true);
}

void addView(Schema& s, CliViewOptions& o) {
  s.value("--size", o.size, "Image size WIDTHxHEIGHT", "size");
  s.value("--azimuth", o.view.azimuthDeg,
          "Degrees about the superior axis (0: from anterior, 90: from the right)");
  s.value("--elevation", o.view.elevationDeg, "Degrees above the axial plane")
      ->check(CLI::Range(-89.9, 89.9));
  s.value("--zoom", o.view.zoom, "Zoom factor (>1 closer)")->check(CLI::PositiveNumber);
  s.pair("--pan", o.panMm, "Pan RIGHT,UP in mm");
  s.value("--step", o.view.stepVoxels, "Sampling step in voxels of the anatomy's smallest spacing")
      ->check(CLI::Range(0.05, 16.0));
  s.value("--terminate-at", o.view.terminateAt, "Early ray termination opacity (1 = the paper's)")
      ->check(CLI::Range(0.0, 1.0));
  s.flag(
      "--no-opacity-correction", o.noOpacityCorrection,
      "Do not correct opacity for the step size (reproduces the paper's lighter 2-voxel images)");
  s.list("--background", o.background, "Background colour R,G,B in 0..1")->expected(3);
  // Given once per plane.
  s.app
      .add_option("--clip", o.clipPlanes,
                  "Clip plane NX,NY,NZ,D in world mm: removes the points with N.p > D (up to 3)")
      ->delimiter(',')
      ->expected(4)
      ->take_all()
      ->allow_extra_args(false);
  s.write(
      "--clip", "list",
      [&o] {
        Given planes;
        for (const std::vector<double>& plane : o.clipPlanes) planes.push_back({joined(plane)});
        return planes;
      },
      {}, true);
  s.flag("--cutaway", o.view.cutaway,
         "Remove only where every clip plane removes (a wedge or corner cut out)");
  // Not checked here: the engine's registry names the known backends in its error.
  s.value("--renderer", o.view.renderer,
          "Backend: auto (default: gpu where EGL lists a GPU, else fast), fast (SIMD, empty-space "
          "skipping), reference (the scalar oracle), gpu (OpenGL 4.5)");
  s.value("--gpu-memory", o.view.gpuMemoryMb,
          "GPU backend: MB of GPU memory for time points kept resident (the rest stream)")
      ->check(CLI::NonNegativeNumber);
}

void addShot(Schema& s, ShotOptions& o) {
  s.choice("--mode", o.mode, engine::renderModeNames(),
           "structural, functional or combined (default: combined with --func, else structural)");
  s.value("--time", o.time,
          "Time point, 0-based (default: the most active one); a fraction such as 10.5 "
          "interpolates between its neighbours");
}

void addFurniture(Schema& s, FurnitureOptions& o) {
  s.flag("--colorbar", o.colorbar,
         "Draw a colour bar per layer shown (its units, a tick at each threshold, +/- halves "
         "when signed)");
  s.flag("--orientation-labels", o.orientationLabels,
         "Label each edge of the view with its anatomical direction (R/L, A/P, S/I)");
  s.flag("--scale-bar", o.scaleBar,
         "Draw a scale bar in mm at the depth of the view's centre (a round length)");
  s.value("--scale-bar-mm", o.scaleBarMm, "The scale bar's length in mm (implies --scale-bar)")
      ->check(CLI::PositiveNumber);
  s.value("--dpi", o.dpi,
          "Resolution: recorded in a PNG; an SVG or PDF page is sized so a pixel is 1/DPI inch "
          "(default 96)")
      ->check(CLI::Range(1.0, 10000.0));
}

void addPicture(Schema& s, PictureOptions& o) {
  addAppearance(s, o.appearance);
  addView(s, o.view);
  addShot(s, o.shot);
}

}  // namespace

void addLoadOptions(CLI::App& cmd, engine::LoadOptions& options, bool anatomyRequired) {
  Schema s{cmd};
  addLoad(s, options, anatomyRequired);
}
void addModelOptions(CLI::App& cmd, engine::ModelOptions& options) {
  Schema s{cmd};
  addModel(s, options);
}
void addAppearanceOptions(CLI::App& cmd, engine::AppearanceOptions& options) {
  Schema s{cmd};
  addAppearance(s, options);
}
void addViewOptions(CLI::App& cmd, CliViewOptions& options) {
  Schema s{cmd};
  addView(s, options);
}
void addShotOptions(CLI::App& cmd, ShotOptions& options) {
  Schema s{cmd};
  addShot(s, options);
}
void addFurnitureOptions(CLI::App& cmd, FurnitureOptions& options) {
  Schema s{cmd};
  addFurniture(s, options);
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

namespace {

/// The writers of the options `add` puts on an app bound to `options`.
template <typename Options, typename Add>
std::vector<OptionWriter> writersOf(CLI::App& app, Options& options, Add&& add) {
  std::vector<OptionWriter> writers;
  Schema s{app, &writers};
  add(s, options);
  return writers;
}

template <typename Options, typename Add>
std::vector<GivenOption> givenOptionsOf(const Options& given, Add&& add) {
  Options options = given, defaults{};
  CLI::App app{"boldray"}, defaultApp{"boldray"};
  const std::vector<OptionWriter> writers = writersOf(app, options, add);
  const std::vector<OptionWriter> defaultWriters = writersOf(defaultApp, defaults, add);
  std::vector<GivenOption> out;
  for (std::size_t i = 0; i < writers.size(); ++i) {
    Given occurrences = writers[i].given();
    if (occurrences == defaultWriters[i].given()) continue;  // the default: nothing to say
    out.push_back({writers[i].name, writers[i].type, writers[i].repeated, std::move(occurrences)});
  }
  return out;
}

template <typename Options, typename Add>
std::vector<std::string> wordsOf(const Options& given, Add&& add) {
  std::vector<std::string> words;
  for (const GivenOption& option : givenOptionsOf(given, add))
    for (const std::vector<std::string>& values : option.occurrences) {
      words.push_back(option.name);
      words.insert(words.end(), values.begin(), values.end());
    }
  return words;
}

void addLoadAll(Schema& s, engine::LoadOptions& o) {
  addLoad(s, o, false);
}

/// Each option of `app` as a row of the table.
nlohmann::json optionRows(const CLI::App& app, const std::vector<OptionWriter>& writers,
                          const std::string& group) {
  nlohmann::json rows = nlohmann::json::array();
  for (const OptionWriter& w : writers) {
    const Given given = w.given();  // of default options: the default
    nlohmann::json row = {{"name", w.name.substr(2)},
                          {"group", group},
                          {"type", w.type},
                          {"repeated", w.repeated},
                          {"help", app.get_option(w.name)->get_description()}};
    if (!w.choices.empty()) row["choices"] = w.choices;
    if (w.type == "flag")
      row["default"] = false;
    else if (given.empty() || w.repeated)
      row["default"] = nullptr;  // none: the engine decides from the data
    else
      row["default"] = given[0][0];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::vector<std::string> optionsToWords(const engine::LoadOptions& options) {
  return wordsOf(options, addLoadAll);
}

std::vector<std::string> optionsToWords(const PictureOptions& options) {
  return wordsOf(options, addPicture);
}

std::vector<GivenOption> givenOptions(const engine::LoadOptions& options) {
  return givenOptionsOf(options, addLoadAll);
}
std::vector<GivenOption> givenOptions(const PictureOptions& options) {
  return givenOptionsOf(options, addPicture);
}
std::vector<GivenOption> givenOptions(const FurnitureOptions& options) {
  return givenOptionsOf(options, addFurniture);
}

const std::set<std::string>& repeatedOptionNames() {
  static const std::set<std::string> names = [] {
    std::set<std::string> out;
    engine::LoadOptions load;
    PictureOptions picture;
    FurnitureOptions furniture;
    CLI::App a{"boldray"}, b{"boldray"}, c{"boldray"};
    std::vector<OptionWriter> writers = writersOf(a, load, addLoadAll);
    for (auto& w : writersOf(b, picture, addPicture)) writers.push_back(std::move(w));
    for (auto& w : writersOf(c, furniture, addFurniture)) writers.push_back(std::move(w));
    for (const OptionWriter& w : writers)
      if (w.repeated) out.insert(w.name.substr(2));
    return out;
  }();
  return names;
}

std::string optionTableJson() {
  engine::LoadOptions load;
  PictureOptions picture;
  CLI::App loadApp{"boldray"}, pictureApp{"boldray"};
  const auto loadWriters = writersOf(loadApp, load, addLoadAll);
  const auto pictureWriters = writersOf(pictureApp, picture, addPicture);
  nlohmann::json table = optionRows(loadApp, loadWriters, "load");
  for (auto& row : optionRows(pictureApp, pictureWriters, "picture")) table.push_back(row);
  return table.dump(1);
}

std::vector<std::string> keywordsToWords(const std::vector<Keyword>& keywords, bool load,
                                         const std::string& what) {
  const std::vector<std::string> names = load ? loadOptionNames() : pictureOptionNames();
  std::vector<std::string> words;
  for (const Keyword& k : keywords) {
    std::string name = k.name;
    std::replace(name.begin(), name.end(), '_', '-');
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string known;
      std::vector<std::string> sorted = names;
      for (std::string& n : sorted) std::replace(n.begin(), n.end(), '-', '_');
      std::sort(sorted.begin(), sorted.end());
      for (const std::string& n : sorted) known += (known.empty() ? "" : ", ") + n;
      throw Error("unknown " + what + " '" + k.name + "' (known: " + known + ")");
    }
    if (k.values.empty()) {
      words.push_back("--" + name);  // a flag
      continue;
    }
    for (const std::string& v : k.values) {
      words.push_back("--" + name);
      words.push_back(v);
    }
  }
  return words;
}

CliViewOptions CliViewOptions::from(const engine::ViewOptions& v) {
  CliViewOptions o;
  o.view = v;
  o.size = std::to_string(v.width) + "x" + std::to_string(v.height);
  if (v.panRightMm != 0 || v.panUpMm != 0) o.panMm = std::pair(v.panRightMm, v.panUpMm);
  if (!(v.background == Rgb{0, 0, 0}))
    o.background = std::vector<double>{v.background.r, v.background.g, v.background.b};
  for (const engine::ClipPlaneSpec& c : v.clipPlanes)
    o.clipPlanes.push_back({c.normal.x, c.normal.y, c.normal.z, c.offsetMm});
  o.noOpacityCorrection = !v.opacityCorrection;
  // What resolve() sets from the shell's fields it keeps at their defaults.
  const engine::ViewOptions defaults;
  o.view.width = defaults.width;
  o.view.height = defaults.height;
  o.view.panRightMm = defaults.panRightMm;
  o.view.panUpMm = defaults.panUpMm;
  o.view.background = defaults.background;
  o.view.clipPlanes.clear();
  o.view.opacityCorrection = defaults.opacityCorrection;
  return o;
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
