#pragma once
// Look-alikes of the paper's two datasets (docs/architecture.md, "Benchmark conditions"): a
// structural 256×256×128 int16 volume and a 4D int16 BOLD run with block-design activation, written
// as NIfTI with correct affines; and real-size runs of the same brain in the shapes fMRIPrep and
// the HCP write (float32, or int16 and float64 to test every datatype). Deterministic from the
// seed.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "boldray/io/nifti_header.h"
#include "boldray/util/error.h"
#include "boldray/volume/realign.h"

namespace boldray::engine {

/// The shape of a synthetic run: the paper's datasets (int16, LAS) or a real-size one.
struct DatasetShape {
  std::int64_t funcDims[3];
  double funcSpacingMm[3];
  std::int64_t timePoints;
  double trSeconds;
  /// A real-size run on its template's grid, zero outside the brain as pipelines write it, made
  /// a time point at a time on all cores; else one of the paper's (int16, one random stream).
  bool templateGrid = false;
  bool rasStorage = false;  ///< x stored left to right (RAS), else right to left (LAS)
  std::string name;         ///< "dataset 1", "fmriprep", ...
  /// The run's voxels (a template-grid run's; the paper's are int16): int16, float32 (as
  /// fMRIPrep and HCP write) or float64.
  io::DataType datatype = io::DataType::Int16;
  /// The anatomy: 256×256×128, 0.9×0.9×1.4 mm (a 230×230×179 mm field of view), LAS.
  std::int64_t anatDims[3] = {256, 256, 128};
  double anatSpacingMm[3] = {0.9, 0.9, 1.4};
};

/// Dataset 1: 64×64×24 × 126, TR 3 s; dataset 2: 80×80×41 × 114, TR 2.5 s.
DatasetShape datasetShape(int dataset);
/// Real-size runs on the 2 mm MNI grids the pipelines write, float32 unless `datatype` says:
/// "fmriprep" (MNI152NLin2009cAsym res-2, 97×115×97 × 200, TR 2 s, RAS) and "hcp"
/// (91×109×91 × 1200, TR 0.72 s, LAS: 4.3 GB of float32 voxels).
DatasetShape largeShape(const std::string& name, io::DataType datatype = io::DataType::Float32);
/// The datatypes a real-size run can be made in, by their NIfTI names (int16, float32, float64).
std::vector<std::string> largeDatatypeNames();
io::DataType largeDatatype(const std::string& name);
/// The names `largeShape` knows.
std::vector<std::string> largeShapeNames();

/// Where the real anatomy comes from when it is installed (Debian's mricron-data).
inline constexpr const char* kRealAnatomyPath = "/usr/share/mricron/templates/ch2bet.nii.gz";

/// Writes `outDir/anat.nii.gz` and `outDir/func.nii.gz`. Uses `anatomySource` (resampled) when
/// that file exists, else a phantom. Returns a one-line description of what was written.
std::string synthesizeDataset(int dataset, const std::string& outDir, std::uint64_t seed,
                              const std::string& anatomySource, Warnings& warnings);
/// The same for any shape; a real-size run is made on all cores and written as it is made.
std::string synthesizeDataset(const DatasetShape& shape, const std::string& outDir,
                              std::uint64_t seed, const std::string& anatomySource,
                              Warnings& warnings);

/// A task run with a real run's signal-to-noise (`boldray synth --realistic`): 64×64×30 EPI of
/// 3.5 mm, TR 2 s, 160 volumes; 20 s of task after every 20 s of rest, convolved with SPM's HRF,
/// as `boldPercent` % signal change in a sphere of left motor cortex (7 mm, about 33 voxels); AR(1)
/// noise of temporal SNR `tsnr`, a linear drift and a slow oscillation; int16 with scaling, as
/// scanners write. Beside it, its events.tsv and the anatomy.
struct RealisticSpec {
  double tsnr = 70;          ///< mean / temporal σ in the brain (real runs: 40–100)
  double boldPercent = 1.5;  ///< task signal change in the sphere (0: a null run)
  double ar1 = 0.3;          ///< the noise's lag-1 autocorrelation
  /// Linear drift over the run, in %, and a slow oscillation (400 s) of a quarter of it: the
  /// same in every seed and voxel, as a scanner's (0: none).
  double driftPercent = 2;
  std::int64_t timePoints = 160;
  double trSeconds = 2;
  std::array<std::int64_t, 3> dims{64, 64, 30};  ///< the EPI's grid, centred on the brain
  double spacingMm = 3.5;
  bool operator==(const RealisticSpec&) const = default;
};
/// The sphere's centre, world mm (left precentral gyrus).
inline constexpr double kRealisticBlobWorld[3] = {-38, -22, 56};
inline constexpr double kRealisticBlobRadiusMm = 7;

/// Writes outDir/anat.nii.gz, outDir/func.nii.gz and outDir/events.tsv; a one-line description.
std::string synthesizeRealistic(const RealisticSpec& spec, const std::string& outDir,
                                std::uint64_t seed, const std::string& anatomySource,
                                Warnings& warnings);

/// A realistic run written while it is "acquired" (`boldray synth --live DIR`), for live runs:
/// DIR/anat.nii.gz, DIR/events.tsv and DIR/motion.tsv (the head motion applied, a row per
/// volume: trans_x trans_y trans_z in mm, rot_x rot_y rot_z in radians, as realignment reports
/// them) first, then volume t as DIR/vol-NNNNN.nii (3D int16 with one scale factor for the run)
/// at t TRs after the start, each written under a temporary name and renamed, as real-time
/// exports do.
struct LiveSynthSpec {
  RealisticSpec run;  ///< its trSeconds is also the pace
  /// Head motion: a slow drift reaching this many mm (and this / 50 radians) by the run's end,
  /// and three jerks of half of it; 0: a still head.
  double motionMm = 0;
  /// Seconds between volumes written (default: the TR; tests write faster than they acquire).
  std::optional<double> paceSeconds;
};
/// The head motion `synthesizeLive` applies to each volume (deterministic from the seed).
std::vector<RigidMotion> simulatedMotion(std::int64_t volumes, double motionMm, std::uint64_t seed);
/// Writes the live run; returns a one-line description once its last volume is written.
/// `afterVolume(t)` is called when volume t is in place.
std::string synthesizeLive(const LiveSynthSpec& spec, const std::string& outDir, std::uint64_t seed,
                           const std::string& anatomySource, Warnings& warnings,
                           const std::function<void(std::int64_t)>& afterVolume = {});
/// The name of live volume `t` in its folder: vol-NNNNN.nii.
std::string liveVolumeName(std::int64_t t);

/// A small synthetic BIDS dataset (`boldray synth --bids`): per subject (and session) a T1w, and
/// runs of a motor task with their events.tsv and JSON sidecars.
struct BidsSynthSpec {
  std::string root;
  int subjects = 4;
  int sessions = 0;  ///< 0: no session level; else ses-1 .. ses-M, each with its own T1w
  int runs = 1;      ///< per session; above 1 the files carry run-N
  /// The odd cases a batch must cope with, on the last run of the first three subjects:
  /// sub-01's header has no TR (only its sidecar has), sub-02's run has no events.tsv, sub-03's
  /// run is truncated.
  bool oddCases = false;
  std::uint64_t seed = 1;
  std::string anatomySource = kRealAnatomyPath;
};

/// The shape of BIDS synth's files: a 1 mm 160×192×160 T1w; runs of 64×64×32 3.5 mm voxels, 80
/// time points at TR 2 s.
DatasetShape bidsShape();

/// Writes the dataset; returns a one-line description.
std::string synthesizeBids(const BidsSynthSpec& spec, Warnings& warnings);

}  // namespace boldray::engine
