// boldray for the browser (Embind): a study loaded from files the page wrote into Emscripten's
// file system, drawn with the engine's own backends from the same words as `boldray render`
// (frontend/command_line.h), so a URL's view and the CLI's draw the same pixels. The page's
// worker (engine_worker.js) is the only caller; one study per object.

#include <emscripten/bind.h>
#include <emscripten/em_asm.h>
#include <emscripten/threading.h>
#include <emscripten/val.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "boldray/boldray.h"
#include "boldray/engine/live_run.h"
#include "boldray/engine/session.h"
#include "boldray/frontend/command_line.h"
#include "boldray/util/parallel.h"

namespace boldray::web {
namespace {

using Words = std::vector<std::string>;

// The colour maps ride inside the module (web/CMakeLists.txt's --embed-file).
const bool dataDirectorySet = [] { return setenv("BOLDRAY_DATA_DIR", "/boldray", 0) == 0; }();

/// Runs `f`, turning the engine's errors into JavaScript Errors with their message.
template <typename F>
auto orJsError(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    emscripten::val::global("Error").new_(std::string(e.what())).throw_();
  }
}

class WebStudy {
 public:
  /// `loadWords`: the load options of `boldray render` (e.g. {"--baseline", "10"}).
  WebStudy(const std::string& anat, const std::string& func, const Words& loadWords) {
    orJsError([&] {
      engine::LoadOptions load = frontend::parseLoadWords(loadWords);
      load.anatPath = anat;
      load.funcPath = func;
      engine::LoadControl control;
      control.onProgress = [](double fraction, const char* stage) {
        // To the page from the worker's own thread (a pool thread's postMessage goes elsewhere).
        if (!emscripten_is_main_runtime_thread()) return;
        EM_ASM({ postMessage({type : 'progress', fraction : $0, stage : UTF8ToString($1)}); },
               fraction, stage);
      };
      study_ = engine::Study::load(load, control);
      // Its GPU backend draws in the WebGL2 context the worker made current.
      session_ = std::make_unique<engine::RenderSession>(study_, engine::RendererContext::Current);
      return 0;
    });
  }

  /// A live run (docs/live.md): the volumes the page writes into `folder` (each renamed into
  /// place) are taken in by takeVolumes; `loadWords` name the events (--events) and the model.
  WebStudy(const std::string& anat, const std::string& folder, const Words& loadWords,
           bool follow) {
    orJsError([&] {
      if (!follow) throw Error("a live study follows a folder");
      engine::LoadOptions load = frontend::parseLoadWords(loadWords);
      load.anatPath = anat;
      engine::FollowOptions options;
      options.dir = folder;
      live_ = std::make_unique<engine::LiveRun>(load, options);
      study_ = live_->study();
      session_ = std::make_unique<engine::RenderSession>(study_, engine::RendererContext::Current);
      return 0;
    });
  }
  /// Takes in the volumes complete in the folder; returns how many (the next picture shows them).
  int takeVolumes() {
    return orJsError([&] {
      int taken = 0;
      while (live_ && live_->takeAvailable()) ++taken;
      if (taken > 0) session_->studyChanged();
      return taken;
    });
  }
  /// The live run as JSON: volumes, flagged, the last one's displacement and stages (ms), the
  /// warnings since the last call, the model's one line. (Written by hand: nlohmann's JSON
  /// would add its code to the module, which the exported page carries.)
  std::string liveInfo() {
    if (!live_) return "{}";
    const auto quoted = [](const std::string& text) {
      std::string q = "\"";
      for (const char c : text) {
        if (c == '"' || c == '\\') q += '\\';
        if (static_cast<unsigned char>(c) >= 0x20) q += c;
      }
      return q + "\"";
    };
    const std::vector<engine::LiveVolume>& v = live_->volumes();
    std::size_t flagged = 0;
    for (const engine::LiveVolume& r : v) flagged += r.flagged;
    char numbers[256];
    std::snprintf(numbers, sizeof numbers, "{\"volumes\": %zu, \"flagged\": %zu", v.size(),
                  flagged);
    std::string j = numbers;
    if (!v.empty()) {
      std::snprintf(numbers, sizeof numbers,
                    ", \"last\": {\"fd\": %.6g, \"readMs\": %.6g, \"realignMs\": %.6g, "
                    "\"modelMs\": %.6g}",
                    v.back().framewiseDisplacementMm, v.back().readMs, v.back().realignMs,
                    v.back().modelMs);
      j += numbers;
    }
    j += ", \"warnings\": [";
    const Warnings warnings = live_->takeWarnings();
    for (std::size_t i = 0; i < warnings.size(); ++i) j += (i ? ", " : "") + quoted(warnings[i]);
    j += "], \"model\": " +
         quoted(study_->model() && live_->result() ? study_->model()->summary() : "") + "}";
    return j;
  }

  int timePoints() const { return static_cast<int>(study_->timePoints()); }
  double repetitionTime() const { return study_->repetitionTimeSeconds(); }
  bool hasFunctional() const { return study_->hasFunctional(); }
  bool statisticalMap() const { return study_->isStatisticalMap(); }
  /// The anatomy header's description (the page shows it as text).
  std::string description() const { return study_->data().anatomyHeader.descrip; }
  std::string warnings() const {
    std::string all;
    for (const std::string& w : study_->warnings()) all += w + "\n";
    return all;
  }
  /// The time `boldray render` shows when no --time is given: a model's map (-1,
  /// kModelMapTime), else the most active time point.
  int defaultTime(const Words& pictureWords) {
    return orJsError([&] {
      if (!study_->hasFunctional()) return 0;
      const frontend::PictureOptions o = frontend::parsePictureWords(pictureWords);
      const auto resources = study_->makeScene(o.appearance, 0);
      return static_cast<int>(study_->defaultTime(*resources));
    });
  }
  /// The model's one line (contrast, threshold, what shows); "" without a model.
  std::string modelSummary() const {
    return study_->model() ? study_->model()->summary() : std::string();
  }

  /// Draws the picture `words` ask for (their --time, or the default time: defaultTime)
  /// with `backend` ("cpu": the fast renderer; "webgl": the GPU backend in the WebGL2 context
  /// the worker made current) and returns its RGBA8 pixels, rows top to bottom: a view into
  /// memory that the next call reuses. A scene is made again only when the appearance changes.
  emscripten::val render(const Words& words, const std::string& backend) {
    return orJsError([&] {
      // A still view sends the same words for every frame: they are parsed once.
      if (words != parsedWords_) {
        parsed_ = parser_.parse(words);
        parsedWords_ = words;
      }
      const frontend::PictureOptions& o = parsed_;
      engine::ViewOptions view = o.view.resolve();
      if (backend == "webgl")
        view.renderer = "gpu";
      else if (backend != "cpu")
        throw Error("renderer=" + backend + ": unknown (cpu or webgl)");
      // The session works out what changed (a new scene only for a new appearance).
      session_->set(o.appearance, view, o.shot.mode, o.shot.time);
      const auto start = std::chrono::steady_clock::now();
      session_->render(frame_);
      renderMs_ =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      // In bands of rows on the pool's threads, as the frame was drawn.
      rgba_.resize(frame_.rgba.size());
      parallel::forRanges(0, frame_.height, 32, [&](int firstRow, int endRow) {
        toOpaqueRgba8Rows(frame_, firstRow, endRow, rgba_.data());
      });
      return emscripten::val(emscripten::typed_memory_view(rgba_.size(), rgba_.data()));
    });
  }
  /// Milliseconds the backend took for the last picture (without the RGBA conversion).
  double renderMs() const { return renderMs_; }

 private:
  std::unique_ptr<engine::LiveRun> live_;  ///< a live run's (declared first: goes last)
  std::shared_ptr<engine::Study> study_;
  std::unique_ptr<engine::RenderSession> session_;
  frontend::PictureWordsParser parser_;
  Words parsedWords_;  // the words `parsed_` was parsed from
  frontend::PictureOptions parsed_;
  Frame frame_;
  std::vector<std::uint8_t> rgba_;
  double renderMs_ = 0;
};

}  // namespace

EMSCRIPTEN_BINDINGS(boldray) {
  emscripten::register_vector<std::string>("Words");
  emscripten::class_<WebStudy>("Study")
      .constructor<const std::string&, const std::string&, const Words&>()
      .constructor<const std::string&, const std::string&, const Words&, bool>()
      .function("takeVolumes", &WebStudy::takeVolumes)
      .function("liveInfo", &WebStudy::liveInfo)
      .function("timePoints", &WebStudy::timePoints)
      .function("repetitionTime", &WebStudy::repetitionTime)
      .function("hasFunctional", &WebStudy::hasFunctional)
      .function("statisticalMap", &WebStudy::statisticalMap)
      .function("warnings", &WebStudy::warnings)
      .function("description", &WebStudy::description)
      .function("defaultTime", &WebStudy::defaultTime)
      .function("modelSummary", &WebStudy::modelSummary)
      .function("render", &WebStudy::render)
      .function("renderMs", &WebStudy::renderMs);
  emscripten::function("version",
                       emscripten::optional_override([] { return std::string(version()); }));
  emscripten::function("threads", &parallel::concurrency);
}

}  // namespace boldray::web
