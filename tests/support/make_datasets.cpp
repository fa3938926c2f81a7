// The synthetic datasets the tests read, made once per build tree by the `synthetic_datasets`
// CTest fixture (tests/CMakeLists.txt) through the engine, before any test that needs them:
// synth datasets 1 and 2 (seed 1, on the real ch2bet anatomy) in DIR/dataset1 and DIR/dataset2,
// and a run of real SNR with its events (`synth --realistic`, seed 1) in DIR/realistic.
// Each is written to a temporary folder and renamed, so a test never sees half a dataset.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "boldray/engine/synth.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: boldray_make_datasets DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  try {
    for (int dataset : {1, 2, 0}) {  // 0: the realistic run
      const fs::path dir =
          fs::path(argv[1]) / (dataset ? "dataset" + std::to_string(dataset) : "realistic");
      if (fs::exists(dir / "func.nii.gz")) continue;  // made by an earlier run of this tree
      const fs::path partial = dir.string() + ".partial";
      fs::remove_all(partial);
      fs::create_directories(partial);
      boldray::Warnings warnings;
      const std::string what =
          dataset ? boldray::engine::synthesizeDataset(dataset, partial.string(), 1,
                                                       boldray::engine::kRealAnatomyPath, warnings)
                  : boldray::engine::synthesizeRealistic(boldray::engine::RealisticSpec{},
                                                         partial.string(), 1, "", warnings);
      fs::remove_all(dir);
      fs::rename(partial, dir);
      std::printf("%s: %s\n", dir.c_str(), what.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray_make_datasets: %s\n", e.what());
    return 1;
  }
  return 0;
}
