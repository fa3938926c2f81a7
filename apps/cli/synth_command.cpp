// `boldray synth`: the paper's datasets, made reproducible.

#include <cstdio>

#include "boldray/engine/synth.h"
#include "commands.h"

namespace boldray::cli {

void addSynthCommand(CLI::App& app) {
  struct Options {
    int dataset = 1;
    std::string out;
    std::uint64_t seed = 1;
    std::string anatomy = engine::kRealAnatomyPath;
    std::string shape;
    std::string datatype = "float32";
    engine::BidsSynthSpec bids;
    bool realistic = false;
    engine::RealisticSpec real;
    std::string live;
    engine::LiveSynthSpec liveSpec;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Write look-alikes of the paper's datasets (or real-size runs): DIR/anat.nii.gz + "
      "DIR/func.nii.gz");
  cmd->add_option("--dataset", o->dataset,
                  "1 (64x64x24 x 126, TR 3 s) or 2 (80x80x41 x 114, TR 2.5 s)")
      ->check(CLI::IsMember({1, 2}));
  cmd->add_option("--shape", o->shape,
                  "A real-size run instead: fmriprep (97x115x97 x 200, TR 2 s) or hcp "
                  "(91x109x91 x 1200, TR 0.72 s: 4.3 GB of voxels)")
      ->check(CLI::IsMember(engine::largeShapeNames()));
  cmd->add_option("--datatype", o->datatype,
                  "--shape: the run's voxels: float32 (default, as the pipelines write), int16 "
                  "or float64")
      ->check(CLI::IsMember(engine::largeDatatypeNames()))
      ->needs("--shape");
  auto* out = cmd->add_option("--out", o->out, "Output folder");
  auto* bids =
      cmd->add_option("--bids", o->bids.root,
                      "Write a small synthetic BIDS dataset into this folder instead: a T1w "
                      "per subject (and session), motor-task runs with events.tsv and "
                      "JSON sidecars");
  bids->excludes(out);
  cmd->add_option("--subjects", o->bids.subjects, "--bids: subjects (default 4)")
      ->check(CLI::Range(1, 999))
      ->needs(bids);
  cmd->add_option("--sessions", o->bids.sessions,
                  "--bids: sessions per subject (default 0: no session level)")
      ->check(CLI::Range(0, 99))
      ->needs(bids);
  cmd->add_option("--runs", o->bids.runs, "--bids: runs per session (default 1)")
      ->check(CLI::Range(1, 99))
      ->needs(bids);
  cmd->add_flag("--odd", o->bids.oddCases,
                "--bids: add the odd cases a batch must cope with, on the last run of sub-01..03: "
                "a header without TR (the sidecar has it), a run without events.tsv, a truncated "
                "run")
      ->needs(bids);
  auto* realistic = cmd->add_flag(
      "--realistic", o->realistic,
      "A task run with a real run's signal-to-noise instead (64x64x30 x 160, 3.5 mm, TR 2 s, 20 s "
      "blocks, AR(1) noise, drift, int16): DIR/func.nii.gz, DIR/events.tsv, DIR/anat.nii.gz");
  auto* live = cmd->add_option(
      "--live", o->live,
      "Write the realistic run into this folder as it is acquired instead: DIR/anat.nii.gz, "
      "DIR/events.tsv, DIR/motion.tsv (the motion applied), then DIR/vol-NNNNN.nii a TR apart "
      "(each renamed into place), for view/render --follow");
  live->excludes(out)->excludes(bids)->excludes(realistic);
  cmd->add_option("--tsnr", o->real.tsnr,
                  "--realistic, --live: temporal SNR in the brain (default 70)")
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--bold", o->real.boldPercent,
                  "--realistic, --live: task signal change in percent (default 1.5; 0: a null "
                  "run)")
      ->check(CLI::Range(0.0, 50.0));
  cmd->add_option("--drift", o->real.driftPercent,
                  "--realistic, --live: linear drift over the run in percent, with a slow "
                  "oscillation of a quarter of it (default 2; 0: none)")
      ->check(CLI::Range(0.0, 50.0));
  cmd->add_option("--tr", o->real.trSeconds,
                  "--realistic, --live: seconds between volumes (default 2)")
      ->check(CLI::Range(0.01, 60.0));
  cmd->add_option("--volumes", o->real.timePoints, "--realistic, --live: volumes (default 160)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--motion", o->liveSpec.motionMm,
                  "--live: head motion, a slow drift reaching MM (and MM/50 rad) by the run's end "
                  "and three jerks of half of it (default 0: a still head)")
      ->check(CLI::Range(0.0, 20.0))
      ->needs(live);
  cmd->add_option("--pace", o->liveSpec.paceSeconds,
                  "--live: seconds between volumes written, when not the TR (a fast replay)")
      ->check(CLI::Range(0.0, 60.0))
      ->needs(live);
  cmd->add_option("--seed", o->seed, "Random seed (same seed, same files)");
  cmd->add_option("--anatomy-source", o->anatomy,
                  "Real T1 to resample (default: mricron-data's ch2bet; phantom when missing)");
  cmd->callback([o, cmd] {
    Warnings warnings;
    for (const char* name : {"--tsnr", "--bold", "--drift", "--tr", "--volumes"})
      if (cmd->count(name) > 0 && !o->realistic && o->live.empty())
        throw Error(std::string("synth ") + name + ": needs --realistic or --live");
    if (!o->live.empty()) {
      o->liveSpec.run = o->real;
      std::printf("writing %lld volumes into %s, one every %g s\n",
                  static_cast<long long>(o->real.timePoints), o->live.c_str(),
                  o->liveSpec.paceSeconds.value_or(o->real.trSeconds));
      std::fflush(stdout);
      const std::string what =
          engine::synthesizeLive(o->liveSpec, o->live, o->seed, o->anatomy, warnings);
      printWarnings(warnings);
      std::printf("wrote %s\n", what.c_str());
      return;
    }
    if (o->out.empty() && o->bids.root.empty())
      throw Error("synth: give --out DIR, --bids DIR or --live DIR");
    o->bids.seed = o->seed;
    o->bids.anatomySource = o->anatomy;
    if (o->realistic && o->out.empty()) throw Error("synth --realistic: give --out DIR");
    const std::string what =
        o->realistic ? engine::synthesizeRealistic(o->real, o->out, o->seed, o->anatomy, warnings)
        : !o->bids.root.empty() ? engine::synthesizeBids(o->bids, warnings)
        : o->shape.empty()
            ? engine::synthesizeDataset(o->dataset, o->out, o->seed, o->anatomy, warnings)
            : engine::synthesizeDataset(
                  engine::largeShape(o->shape, engine::largeDatatype(o->datatype)), o->out, o->seed,
                  o->anatomy, warnings);
    printWarnings(warnings);
    std::printf("wrote %s\n", what.c_str());
  });
}

}  // namespace boldray::cli
