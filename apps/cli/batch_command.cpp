// `boldray batch`: every run of a BIDS dataset rendered (three modes, a turntable, the time
// series) into a report, in one process or over MPI ranks (`mpirun -n N boldray batch ...`).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "batch_dispatch.h"
#include "boldray/batch/report.h"
#include "boldray/engine/backends.h"
#include "boldray/frontend/command_line.h"
#include "boldray/frontend/web_export.h"
#include "boldray/util/progress.h"
#include "commands.h"

namespace boldray::cli {
namespace {

struct BatchCommandOptions {
  std::string dataset, out;
  batch::RunSelection selection;
  std::vector<std::string> filter;
  bool retryFailed = false;
  bool interactive = false;
  engine::LoadOptions load;
  engine::AppearanceOptions appearance;
  frontend::CliViewOptions view;
  frontend::ShotOptions shot;
  int movieFrames = 72;
  int framesPerVolume = 1;
  std::optional<double> fps;
};

/// The batch's progress: a bar with runs done and time left on a terminal, else a line per
/// run (cluster logs). Rank 0 only.
class BatchProgress {
 public:
  explicit BatchProgress(const std::vector<batch::BidsRun>& runs)
      : runs_(runs), bar_("batch", static_cast<std::int64_t>(runs.size())) {}

  void runFinished(std::size_t i, const batch::RunOutcome& outcome, double seconds, int rank) {
    ++done_;
    failed_ += outcome.failed;
    kept_ += outcome.skipped;
    made_ += !outcome.skipped;
    if (!stderrIsTerminal()) {
      std::fprintf(stderr, "[%zu/%zu] %s: %s%s (%.1f s, rank %d)\n", done_, runs_.size(),
                   runs_[i].id.c_str(), outcome.failed ? "FAILED" : "ok",
                   outcome.skipped ? ", kept from an earlier batch" : "", seconds, rank);
      return;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double perRun = done_ ? elapsed / static_cast<double>(done_) : 0;
    const double left = perRun * static_cast<double>(runs_.size() - done_);
    char stage[128];
    std::snprintf(stage, sizeof stage, "%zu/%zu runs, %zu failed, about %s left", done_,
                  runs_.size(), failed_, durationText(left).c_str());
    bar_.update(static_cast<std::int64_t>(done_), stage);
  }

  void finish(const std::string& report) {
    bar_.finish();
    std::printf(
        "batch: %zu run%s (%zu made, %zu kept from an earlier batch), %zu failed; "
        "report: %s\n",
        runs_.size(), runs_.size() == 1 ? "" : "s", made_, kept_, failed_, report.c_str());
  }

 private:
  static std::string durationText(double seconds) {
    char text[32];
    if (seconds < 90)
      std::snprintf(text, sizeof text, "%.0f s", seconds);
    else
      std::snprintf(text, sizeof text, "%.0f min", seconds / 60);
    return text;
  }

  const std::vector<batch::BidsRun>& runs_;
  Progress bar_;
  std::size_t done_ = 0, failed_ = 0, kept_ = 0, made_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// The look's options as words, from CLI11's own listing of what was given (minus what selects
/// runs): a rerun with other options makes its runs again, and an interactive page gets them.
std::vector<std::string> lookWords(const CLI::App& cmd) {
  std::istringstream listing(cmd.config_to_str(false, false));
  std::string line;
  std::vector<std::string> words;
  while (std::getline(listing, line)) {
    const std::string key = line.substr(0, line.find('='));
    bool selects = line.empty();
    for (const char* skip : {"dataset", "out", "filter", "task", "space", "retry-failed"})
      selects = selects || key == skip;
    if (selects) continue;
    // key=value (TOML: strings quoted, lists in brackets) as the command line's --key value.
    std::string value = line.substr(key.size() + 1);
    std::erase(value, '"');
    if (value.starts_with('['))
      std::erase_if(value, [](char c) { return c == '[' || c == ']' || c == ' '; });
    words.push_back("--" + key);
    if (value != "true") words.push_back(value);
  }
  return words;
}

std::string joined(const std::vector<std::string>& words) {
  std::string text;
  for (const std::string& w : words) text += (text.empty() ? "" : " ") + w;
  return text;
}

void runBatch(const BatchCommandOptions& o, const std::vector<std::string>& words) {
  const std::string fingerprint = joined(words);
  MpiJob mpi;
  batch::BatchLook look;
  look.load = o.load;
  look.appearance = o.appearance;
  look.view = o.view.resolve();
  look.time = o.shot.time;
  look.turntableFrames = o.movieFrames;
  look.framesPerVolume = o.framesPerVolume;
  look.fps = o.fps;
  look.fingerprint = fingerprint;
  engine::checkRendererName(look.view.renderer);
  if (o.interactive) {
    frontend::WebExport base;
    frontend::splitRenderWords(words, base.loadWords, base.pictureWords);
    const std::string site = frontend::webSiteFolder();  // missing: said before any run
    look.interactivePage = [site, base](const batch::BidsRun& run,
                                        const engine::LoadOptions& load) {
      frontend::WebExport page = base;
      page.anatomy = frontend::webInputFromFile(load.anatPath);
      page.functional = {frontend::webInputFromFile(load.funcPath)};
      frontend::addLoadInputs(load, page);
      page.title = run.id;
      return frontend::exportedPage(site, page);
    };
  }
  const RenderRun render = [&](const batch::BidsRun& run) {
    return batch::processRun(run, look, o.out, o.retryFailed);
  };
  if (mpi.rank() != 0) {
    mpi.distribute({}, render, nullptr);
    return;
  }
  batch::BidsDataset dataset;
  try {
    batch::RunSelection selection = o.selection;
    selection.subjects = o.filter;
    dataset = batch::scanBidsDataset(o.dataset, selection);
    std::filesystem::create_directories(o.out);
  } catch (...) {
    mpi.distribute({}, render, nullptr);  // the other ranks stop
    throw;
  }
  if (mpi.active())
    std::fprintf(stderr, "batch: %zu runs over %d ranks\n", dataset.runs.size(), mpi.size());
  BatchProgress progress(dataset.runs);
  const std::vector<batch::RunOutcome> outcomes =
      mpi.distribute(dataset.runs, render,
                     [&](std::size_t i, const batch::RunOutcome& outcome, double seconds,
                         int rank) { progress.runFinished(i, outcome, seconds, rank); });
  batch::ReportInput report;
  report.datasetName = dataset.name;
  report.datasetPath = o.dataset;
  report.options = fingerprint;
  report.imageWidth = look.view.width;
  report.imageHeight = look.view.height;
  for (const batch::RunOutcome& outcome : outcomes) report.records.push_back(outcome.record);
  // Computed here, on rank 0, once every rank's runs are written: a mean and a variance a voxel.
  if (look.load.glm) report.group = batch::groupLevel(report.records, look, o.out);
  batch::writeReport(o.out, report);
  progress.finish(o.out + "/index.html");
}

/// Removes an option `add*Options` put on `cmd` that a batch takes from the dataset instead.
void removeOption(CLI::App& cmd, const char* name) {
  cmd.remove_option(cmd.get_option(name));
}

}  // namespace

void addBatchCommand(CLI::App& app) {
  auto o = std::make_shared<BatchCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Render every BOLD run of a BIDS dataset (three modes, a turntable and the time-series "
      "movie) into an HTML report; under mpirun, over all ranks");
  cmd->add_option("dataset", o->dataset, "BIDS dataset folder (raw, or derivatives with --space)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "Output folder: index.html, report.json, runs/ID/...")
      ->required();
  cmd->add_option("--space", o->selection.space,
                  "Derivatives: the space- label of the runs and anatomy (fMRIPrep's "
                  "space-NAME_desc-preproc_bold with its desc-preproc_T1w), e.g. "
                  "MNI152NLin2009cAsym or T1w");
  cmd->add_option("--filter", o->filter, "Only these subjects: sub-01,sub-02 (or 01,02)")
      ->delimiter(',');
  cmd->add_option("--task", o->selection.task, "Only runs of this task");
  cmd->add_flag("--retry-failed", o->retryFailed,
                "Render again the runs an earlier batch recorded as failed (their inputs "
                "unchanged)");
  frontend::addLoadOptions(*cmd, o->load, false);
  for (const char* name : {"--anat", "--func", "--events", "--tr"}) removeOption(*cmd, name);
  frontend::addShotOptions(*cmd, o->shot);
  removeOption(*cmd, "--mode");
  frontend::addAppearanceOptions(*cmd, o->appearance);
  frontend::addViewOptions(*cmd, o->view);
  cmd->add_option("--movie-frames", o->movieFrames, "Turntable: frames in one turn")
      ->check(CLI::Range(2, 36000));
  cmd->add_option("--frames-per-volume", o->framesPerVolume,
                  "Time movie: frames per time point; above 1 the frames between are "
                  "interpolated")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--fps", o->fps, "Movie frame rate (default 24 turntable, 10 time)")
      ->check(CLI::Range(0.1, 240.0));
  cmd->add_flag("--interactive", o->interactive,
                "Also write each run's interactive page (as boldray export: one file, opens from "
                "disk), linked from its row");
  cmd->callback([o, cmd] { runBatch(*o, lookWords(*cmd)); });
}

}  // namespace boldray::cli
