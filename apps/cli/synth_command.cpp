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
                  "A real-size float32 run instead: fmriprep (97x115x97 x 200, TR 2 s) or hcp "
                  "(91x109x91 x 1200, TR 0.72 s: 4.3 GB of voxels)")
      ->check(CLI::IsMember(engine::largeShapeNames()));
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--seed", o->seed, "Random seed (same seed, same files)");
  cmd->add_option("--anatomy-source", o->anatomy,
                  "Real T1 to resample (default: mricron-data's ch2bet; phantom when missing)");
  cmd->callback([o] {
    Warnings warnings;
    const std::string what =
        o->shape.empty()
            ? engine::synthesizeDataset(o->dataset, o->out, o->seed, o->anatomy, warnings)
            : engine::synthesizeDataset(engine::largeShape(o->shape), o->out, o->seed, o->anatomy,
                                        warnings);
    printWarnings(warnings);
    std::printf("wrote %s\n", what.c_str());
  });
}

}  // namespace boldray::cli
