#pragma once
// Helpers shared by the tests: temporary folders, NIfTI fixtures written at test time,
// the nibabel oracle, running the boldray executable.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "boldray/engine/options.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/volume/volume.h"

namespace boldray::test {

/// The tests' source folder (tests/) and their build folder. Functions, not macros in every test:
/// a test's object then does not name the checkout, and a clean clone elsewhere reuses it from
/// the compiler cache.
std::string testSourceDir();
std::string testBinaryDir();
/// The boldray executable of this tree.
std::string boldrayExecutable();

/// The folder of synth dataset 1 or 2 (anat.nii.gz, func.nii.gz; seed 1, real anatomy), or for
/// kRealisticDataset the run of real SNR `synth --realistic` makes (with events.tsv), made once
/// per build tree by the `synthetic_datasets` fixture. Read it; write nothing there.
inline constexpr int kRealisticDataset = 0;
std::string syntheticDataset(int dataset);
/// The realistic run with its anatomy and events, loaded with its model (--glm).
engine::LoadOptions realisticModelLoad();

/// A fresh folder under the build tree, private to the running test (removed and recreated).
std::string scratchDir(const std::string& name);

/// Voxels of `values` as raw bytes of `type` (host byte order).
std::vector<std::uint8_t> encodeVoxels(const std::vector<double>& values, io::DataType type);

/// Writes `bytes` to `path` as they are.
void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> readBytes(const std::string& path);

/// Folder of python3-nibabel's test data.
std::string nibabelDataDir();
/// Runs tests/oracle/nibabel_oracle.py on `path` with Debian's /usr/bin/python3; its JSON.
nlohmann::json nibabelOracle(const std::string& path);
/// Runs tests/oracle/SCRIPT with `args` (shell-quoted by the caller) in Debian's /usr/bin/python3;
/// the JSON it prints.
nlohmann::json pythonOracle(const std::string& script, const std::string& args);
/// The oracle on many files in one Python process: a JSON list, one object (with "status") each.
nlohmann::json nibabelOracleMany(const std::vector<std::string>& paths);

/// Result of running a command.
struct CommandResult {
  int exitCode = -1;
  std::string output;  ///< stdout and stderr together
};
/// Runs the boldray executable with `args` (shell-quoted by the caller where needed).
CommandResult runBoldray(const std::string& args);
/// The same with environment assignments ("NAME=value ...") for that run only.
CommandResult runBoldrayWithEnvironment(const std::string& assignments, const std::string& args);
/// The same on a pseudo-terminal (util-linux's `script`), as a user at a terminal runs it.
CommandResult runBoldrayInTerminal(const std::string& assignments, const std::string& args);

/// A volume on `grid` with voxels from f(i, j, k).
template <typename F>
Volume makeVolume(const Grid& grid, F&& f) {
  Volume v;
  v.grid = grid;
  v.voxels.resize(static_cast<std::size_t>(grid.voxelCount()));
  std::size_t n = 0;
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i)
        v.voxels[n++] = static_cast<float>(
            f(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)));
  return v;
}

}  // namespace boldray::test
