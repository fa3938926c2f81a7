// `boldray bench --batch`: runs per minute of `boldray batch` over a synthetic BIDS dataset, in
// one process and under `mpirun -n 2` and `-n 3` on this machine, each into a fresh folder,
// median of --runs batches.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "bench_measure.h"
#include "boldray/engine/synth.h"
#include "boldray/util/error.h"
#include "boldray/util/process.h"
#include "commands.h"

namespace boldray::cli {
namespace {
namespace fs = std::filesystem;

/// Runs `argv` with its output to /dev/null; its wall time in seconds. Throws when it fails.
double timedRun(const std::vector<std::string>& argv) {
  const auto start = Clock::now();
  if (runProgram(argv, /*quiet=*/true) != 0) {
    std::string command;
    for (const std::string& a : argv) command += (command.empty() ? "" : " ") + a;
    throw Error("bench --batch: failed: " + command);
  }
  return seconds(start, Clock::now());
}

}  // namespace

void runBatchBench(const BenchOptions& o, int subjects) {
  const fs::path root = fs::path(o.dataDir) / ("bids-" + std::to_string(subjects));
  if (!fs::exists(root / "participants.tsv")) {
    engine::BidsSynthSpec spec;
    spec.root = root.string();
    spec.subjects = subjects;
    Warnings warnings;
    engine::synthesizeBids(spec, warnings);
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const fs::path work = fs::path(o.dataDir) / "batch-bench";
  std::printf(
      "## boldray bench --batch: %d runs (synth --bids --subjects %d) at %s, 72-frame "
      "turntable + 80-frame time movie each; median of %d batches\n\n"
      "| ranks | runs per minute | vs 1 rank | seconds per batch |\n|---|---|---|---|\n",
      subjects, subjects, o.size.c_str(), o.runs);
  double oneRank = 0;
  for (const int ranks : {1, 2, 3}) {
    std::vector<double> times;
    for (int i = 0; i < o.runs; ++i) {
      fs::remove_all(work);
      std::vector<std::string> argv;
      if (ranks > 1) {
        argv = {"mpirun", "--oversubscribe", "--bind-to", "none", "-n", std::to_string(ranks)};
        if (::geteuid() == 0) argv.insert(argv.begin() + 1, "--allow-run-as-root");
      }
      for (const std::string& a : {self, std::string("batch"), root.string(), std::string("--out"),
                                   work.string(), std::string("--size"), o.size})
        argv.push_back(a);
      times.push_back(timedRun(argv));
    }
    const double median = stats(times).median;
    const double perMinute = subjects * 60.0 / median;
    if (ranks == 1) oneRank = perMinute;
    std::printf("| %d | %.2f | %.2fx | %.1f |\n", ranks, perMinute, perMinute / oneRank, median);
    std::fflush(stdout);
  }
  fs::remove_all(work);
  std::printf(
      "\n%u cores here; ranks started with --bind-to none, each rendering on all of them.\n",
      std::thread::hardware_concurrency());
}

}  // namespace boldray::cli
