#include "boldray/batch/run_job.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>

#include "boldray/engine/clusters.h"
#include "boldray/engine/glm.h"
#include "boldray/engine/info.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/session.h"
#include "boldray/figure/design_plot.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/png.h"
#include "boldray/util/error.h"

namespace boldray::batch {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

/// The header fields a report shows, from `boldray info --json`'s description; the error
/// instead when the header cannot be read.
json headerSummary(const std::string& path) {
  if (path.empty()) return nullptr;
  try {
    const json info = json::parse(engine::describeFileJson(path));
    json out;
    for (const char* key : {"dims", "pixdim", "datatype", "repetition_time_s", "orientation",
                            "transform_source", "warnings"})
      out[key] = info.at(key);
    return out;
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
}

/// The files a run is made from: a change to any (or a new one) makes it again.
std::vector<std::string> inputsOf(const BidsRun& run) {
  std::vector<std::string> inputs;
  for (const std::string* p : {&run.boldPath, &run.anatPath, &run.eventsPath, &run.sidecarPath})
    if (!p->empty()) inputs.push_back(*p);
  return inputs;
}

/// The record kept when it is complete and newer than every input, made with these options.
std::optional<RunOutcome> keptRecord(const BidsRun& run, const BatchLook& look,
                                     const std::string& outDir, const fs::path& recordPath,
                                     bool retryFailed) {
  std::error_code ec;
  const auto recordTime = fs::last_write_time(recordPath, ec);
  if (ec) return std::nullopt;
  std::ifstream in(recordPath);
  const json record = json::parse(in, nullptr, false);
  if (record.is_discarded() || !record.is_object() ||
      record.value("fingerprint", "") != look.fingerprint ||
      record.value("inputs", json::array()) != json(inputsOf(run)))
    return std::nullopt;
  const bool failed = record.value("status", "") != "ok";
  if (failed && retryFailed) return std::nullopt;
  for (const std::string& input : inputsOf(run)) {
    const auto t = fs::last_write_time(input, ec);
    if (ec || t > recordTime) return std::nullopt;
  }
  const json outputs = record.value("outputs", json::object());
  for (const auto& [name, file] : outputs.items())
    if (!file.is_string() || !fs::is_regular_file(fs::path(outDir) / file.get<std::string>(), ec))
      return std::nullopt;
  return RunOutcome{record.dump(2), failed, true};
}

/// Removes what a killed batch left under temporary names in a run's folder.
void removeLeftovers(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> leftovers;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (io::isPartialName(it->path().filename().string())) leftovers.push_back(it->path());
  for (const fs::path& p : leftovers) fs::remove_all(p, ec);
}

/// The TR to use: the sidecar's RepetitionTime when it has one (BIDS makes it authoritative),
/// with a warning when the header's is missing or differs.
void chooseTr(const BidsRun& run, const json& boldHeader, engine::LoadOptions& load, json& record,
              std::vector<std::string>& warnings) {
  const double headerTr = boldHeader.is_object() ? boldHeader.value("repetition_time_s", 0.0) : 0.0;
  record["tr_s"] = headerTr;
  record["tr_source"] = headerTr > 0 ? "header" : "none";
  if (!run.sidecarTrSeconds) return;
  const double sidecarTr = *run.sidecarTrSeconds;
  char text[256];
  if (headerTr <= 0) {
    std::snprintf(text, sizeof text,
                  "header has no TR (pixdim[4] = 0): using the sidecar's RepetitionTime %g s",
                  sidecarTr);
    warnings.emplace_back(text);
  } else if (std::abs(headerTr - sidecarTr) > 1e-3 * sidecarTr) {
    std::snprintf(text, sizeof text,
                  "header TR %g s differs from the sidecar's RepetitionTime %g s: using the "
                  "sidecar's",
                  headerTr, sidecarTr);
    warnings.emplace_back(text);
  }
  load.repetitionTimeSeconds = sidecarTr;
  record["tr_s"] = sidecarTr;
  record["tr_source"] = "sidecar";
}

/// The baseline a run gets: its events' rest volumes (as --events) unless the options choose
/// another; said in the record.
std::string chooseBaseline(const BidsRun& run, engine::LoadOptions& load,
                           std::vector<std::string>& warnings) {
  if (load.glm) {  // a model: the run's events (a batch's --blocks are every run's design)
    if (!load.blocks.empty()) return "a model of the block design (--blocks)";
    if (!run.eventsPath.empty()) {
      load.eventsPath = run.eventsPath;
      return "a model of the events of " + fs::path(run.eventsPath).filename().string();
    }
    load.glm = false;
    warnings.push_back("no events.tsv: no model");
  }
  const bool ownBaseline =
      !load.blocks.empty() || load.activity.baseline != BaselineKind::FirstVolumes;
  if (!ownBaseline && !run.eventsPath.empty()) {
    load.eventsPath = run.eventsPath;
    return "rest volumes outside the events of " + fs::path(run.eventsPath).filename().string();
  }
  if (ownBaseline) return load.blocks.empty() ? "rolling mean" : "rest blocks (--blocks)";
  const std::string first =
      load.baselineVolumes == 1
          ? "the first volume"
          : "the mean of the first " + std::to_string(load.baselineVolumes) + " volumes";
  if (run.eventsPath.empty()) warnings.push_back("no events.tsv: the baseline is " + first);
  return first;
}

/// Renders the pictures and movies into `dir`; their names (relative to `outDir`) go to
/// record["outputs"] as each is finished.
void renderRun(engine::Study& study, const BatchLook& look, const fs::path& dir,
               const std::string& relDir, json& record) {
  json& outputs = record["outputs"];
  const std::vector<RenderMode> modes =
      study.hasFunctional() ? std::vector<RenderMode>{RenderMode::Structural,
                                                      RenderMode::Functional, RenderMode::Combined}
                            : std::vector<RenderMode>{RenderMode::Structural};
  engine::RenderSession session(study);
  Frame frame;
  for (const RenderMode mode : modes) {
    session.set(look.appearance, look.view, mode, look.time);
    const std::string name = std::string(renderModeName(mode));
    session.render(frame);
    io::writePng((dir / (name + ".png")).string(), toRgb8(frame));
    outputs[name] = relDir + "/" + name + ".png";
  }
  if (study.hasFunctional() && study.model()) {
    record["model"] = study.model()->summary();
  } else if (study.hasFunctional()) {
    record["time_point"] = session.time();
    record["threshold"] = session.resources().scene.functional.threshold;
  }
  for (const bool turntable : {true, false}) {
    if (!turntable && study.timePoints() < 2) break;
    engine::MovieSpec spec;
    spec.turntable = turntable;
    spec.frames = look.turntableFrames;
    spec.framesPerVolume = look.framesPerVolume;
    spec.fps = look.fps.value_or(turntable ? 24.0 : 10.0);
    const std::string name = turntable ? "turntable" : "time";
    session.writeMovie(spec, (dir / (name + ".mp4")).string(), [](int, int) {});
    outputs[name] = relDir + "/" + name + ".mp4";
  }
}

/// A run's model beside its pictures: its maps, design and model JSON in DIR/glm (as `boldray
/// glm` writes them), and its clusters by z with the AAL atlas's labels when it is installed.
void writeModel(engine::Study& study, const engine::LoadOptions& load, const fs::path& dir,
                const std::string& relDir, json& record) {
  const engine::GlmOptions options = engine::glmOptionsOf(load);
  json maps = json::array();
  for (const std::string& path :
       engine::writeGlmOutputs(*study.model()->result, options, (dir / "glm").string()))
    maps.push_back(relDir + "/glm/" + fs::path(path).filename().string());
  std::optional<LabelAtlas> atlas;
  Warnings ignored;
  for (const engine::InstalledAtlas& a : engine::installedAtlases())
    if (a.name == "aal") atlas = engine::loadAtlas(a.name, "", ignored);
  const std::string design =
      engine::glmOutputPrefix(options, (dir / "glm").string()) + "_design.png";
  figure::writeDesignPng(design, study.model()->result->design);
  maps.push_back(relDir + "/glm/" + fs::path(design).filename().string());
  record["outputs"]["model"] = maps;
  const auto resources = study.makeScene({}, engine::kModelMapTime);
  record["model_clusters"] = json::parse(engine::clusterTableJson(
      engine::clusterTable(study, *resources, engine::kModelMapTime, atlas ? &*atlas : nullptr)));
}

}  // namespace

std::optional<LabelAtlas> reportAtlas() {
  Warnings ignored;
  for (const engine::InstalledAtlas& a : engine::installedAtlases())
    if (a.name == "aal") return engine::loadAtlas(a.name, "", ignored);
  return std::nullopt;
}

std::string runFolder(const BidsRun& run) {
  return "runs/" + run.id;
}

RunOutcome processRun(const BidsRun& run, const BatchLook& look, const std::string& outDir,
                      bool retryFailed) {
  const std::string relDir = runFolder(run);
  const fs::path dir = fs::path(outDir) / relDir;
  const fs::path recordPath = dir / "run.json";
  if (auto kept = keptRecord(run, look, outDir, recordPath, retryFailed)) return *kept;
  fs::create_directories(dir);
  removeLeftovers(dir);
  // The run as the scan found it (runToJson, the one list of its fields), then what was made.
  json record = json::parse(runToJson(run));
  record.erase("error");  // set below, with this run's own failure if it has one
  record["inputs"] = inputsOf(run);
  record["fingerprint"] = look.fingerprint;
  record["outputs"] = json::object();
  record["bold_header"] = headerSummary(run.boldPath);
  record["anat_header"] = headerSummary(run.anatPath);
  std::vector<std::string> warnings = run.warnings;
  std::string error = run.error;
  if (error.empty()) {
    engine::LoadOptions load = look.load;
    load.anatPath = run.anatPath;
    load.funcPath = run.boldPath;
    chooseTr(run, record["bold_header"], load, record, warnings);
    record["baseline"] = chooseBaseline(run, load, warnings);
    try {
      const auto study = engine::Study::load(load);
      warnings.insert(warnings.end(), study->warnings().begin(), study->warnings().end());
      renderRun(*study, look, dir, relDir, record);
      if (study->model()) writeModel(*study, load, dir, relDir, record);
      if (look.interactivePage) {
        const std::string page = look.interactivePage(run, load);
        io::writeFileAtomically((dir / "view.html").string(), page);
        record["outputs"]["interactive"] = relDir + "/view.html";
      }
    } catch (const engine::Interrupted&) {
      throw;
    } catch (const std::bad_alloc&) {
      error = "out of memory while loading or rendering " + run.boldPath +
              " (try --storage ondemand or a smaller --size)";
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  record["warnings"] = warnings;
  record["status"] = error.empty() ? "ok" : "failed";
  if (!error.empty()) record["error"] = error;
  const std::string text = record.dump(2);
  io::writeFileAtomically(recordPath.string(), text);
  return {text, !error.empty(), false};
}

}  // namespace boldray::batch
