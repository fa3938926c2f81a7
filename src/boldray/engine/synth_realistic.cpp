// `synth --realistic` (a task run with a real run's signal-to-noise) and `synth --live` (the same
// run written volume by volume, as a scanner's real-time export writes it, with head motion).

#include <chrono>
#include <filesystem>
#include <thread>

#include "boldray/engine/synth.h"
#include "boldray/engine/synth_parts.h"
#include "boldray/io/file_bytes.h"
#include "boldray/model/design.h"
#include "boldray/util/parallel.h"
#include "boldray/volume/spatial_smoothing.h"

namespace boldray::engine {
namespace {

/// The realistic run's EPI, made a volume at a time in order (its noise is one stream): the
/// anatomy's brain in EPI contrast on a 3.5 mm slab, a block task in a sphere of left motor
/// cortex, AR(1) noise, a scanner's drift.
class RealisticRun {
 public:
  RealisticRun(const RealisticSpec& spec, const SyntheticAnatomy& anatomy, Random& random)
      : spec_(spec), anatomy_(anatomy.volume), random_(random) {
    const double spacing[3] = {spec.spacingMm, spec.spacingMm, spec.spacingMm};
    worldFromVoxel_ =
        storageWorldFromVoxel(spec.dims.data(), spacing, kBrainCentreWorld + Vec3{0, 0, 8});
    makeHead();
    baseline_.resize(perVolume());
    inBlob_.resize(perVolume());
    for (std::int64_t k = 0, i = 0; k < dims()[2]; ++k)
      for (std::int64_t y = 0; y < dims()[1]; ++y)
        for (std::int64_t x = 0; x < dims()[0]; ++x, ++i) {
          const Voxel v = voxelAt({double(x), double(y), double(k)}, nullptr);
          baseline_[std::size_t(i)] = v.baseline;
          inBlob_[std::size_t(i)] = v.blob;
        }
    // The task: blocks convolved with SPM's HRF (the model's own regressor), peak 1.
    events_ = model::blockEvents(20, 20, 0, double(spec.timePoints) * spec.trSeconds);
    frames_ = model::frameTimes(spec.timePoints, spec.trSeconds, 0);
    response_ = model::taskRegressors(events_, frames_, spec.trSeconds, {})[0];
    const double peak = *std::max_element(response_.begin(), response_.end());
    for (double& r : response_) r /= peak;
    // AR(1) noise whose stationary σ is the baseline over the temporal SNR (outside the brain,
    // a few units, as a scanner's background).
    noise_.resize(perVolume());
    sigma_.resize(perVolume());
    for (std::size_t i = 0; i < perVolume(); ++i) {
      sigma_[i] = baseline_[i] > 100 ? baseline_[i] / spec.tsnr : 4.0;
      noise_[i] = sigma_[i] * random_.normal();
    }
  }

  const std::array<std::int64_t, 3>& dims() const { return spec_.dims; }
  std::size_t perVolume() const { return std::size_t(dims()[0] * dims()[1] * dims()[2]); }
  const Mat4& worldFromVoxel() const { return worldFromVoxel_; }
  const std::vector<model::Event>& events() const { return events_; }
  std::size_t blobVoxels() const {
    return std::size_t(std::count(inBlob_.begin(), inBlob_.end(), true));
  }
  /// The largest value a volume can hold (the int16 scale factor's, fixed before the run).
  double largestPossible() const {
    double largest = 0;
    for (std::size_t i = 0; i < perVolume(); ++i)
      largest =
          std::max(largest, baseline_[i] * (1 + spec_.driftPercent / 80 + spec_.boldPercent / 100) +
                                6 * sigma_[i]);
    return largest;
  }

  /// Volume `t` (the next one: 0, 1, …) into `out`; with `headFromMoved`, the head moved (the
  /// voxel at world point q shows the head's point headFromMoved(q)) — its signal moves, the
  /// scanner's noise does not.
  void next(std::int64_t t, const Mat4* headFromMoved, float* out) {
    const double seconds = frames_[std::size_t(t)], runEnd = frames_.back();
    const double drift = 1 + spec_.driftPercent / 100 * seconds / runEnd +
                         spec_.driftPercent / 400 * std::sin(2 * std::numbers::pi * seconds / 400);
    const double innovation = std::sqrt(1 - spec_.ar1 * spec_.ar1);
    for (std::int64_t k = 0, i = 0; k < dims()[2]; ++k)
      for (std::int64_t y = 0; y < dims()[1]; ++y)
        for (std::int64_t x = 0; x < dims()[0]; ++x, ++i) {
          const auto v = std::size_t(i);
          if (t > 0) noise_[v] = spec_.ar1 * noise_[v] + innovation * sigma_[v] * random_.normal();
          const Voxel voxel = headFromMoved
                                  ? voxelAt({double(x), double(y), double(k)}, headFromMoved)
                                  : Voxel{baseline_[v], inBlob_[v]};
          const double task = voxel.blob ? spec_.boldPercent / 100 * response_[std::size_t(t)] : 0;
          out[v] = float(voxel.baseline * (drift + task) + noise_[v]);
        }
  }

 private:
  /// The EPI's baseline signal at the head's point `p`, and whether the task's sphere holds it.
  std::pair<double, bool> headAt(Vec3 p) const {
    double a = 0;
    if (!sampleTrilinear(anatomy_, anatomy_.grid.voxelFromWorld.transformPoint(p), a)) a = 0;
    const Vec3 blob{kRealisticBlobWorld[0], kRealisticBlobWorld[1], kRealisticBlobWorld[2]};
    return {a > 80 ? 450.0 + 0.6 * a : 25.0, a > 80 && length(p - blob) <= kRealisticBlobRadiusMm};
  }
  /// The head's signal as the EPI sees it, band-limited: on a grid of half the EPI's voxels
  /// reaching 4 voxels past the slab, blurred by the acquisition's point spread (a Gaussian of
  /// one voxel's FWHM). A voxel of a volume samples it at its centre, so a moved head gives the
  /// same picture moved, as a scanner's does (point samples of the head's sharp edges would
  /// alias: a moved head would look changed, and realignment could not be held to a tenth of a
  /// millimetre). The task's sphere stays sharp: a voxel is in it or not.
  void makeHead() {
    constexpr double kPast = 4, kFine = 0.5;
    const std::array<std::int64_t, 3> dims = {
        std::int64_t((double(spec_.dims[0]) + 2 * kPast) / kFine),
        std::int64_t((double(spec_.dims[1]) + 2 * kPast) / kFine),
        std::int64_t((double(spec_.dims[2]) + 2 * kPast) / kFine)};
    const double start = -kPast - kFine / 2;
    const Grid grid = Grid::make(dims, worldFromVoxel_ * Mat4::translation({start, start, start}) *
                                           Mat4::scale({kFine, kFine, kFine}));
    headSignal_ = {grid, std::vector<float>(std::size_t(grid.voxelCount())), nullptr};
    parallel::forEach(std::int64_t{0}, dims[2], [&](std::int64_t k) {
      for (std::int64_t j = 0; j < dims[1]; ++j)
        for (std::int64_t i = 0; i < dims[0]; ++i)
          headSignal_.voxels[std::size_t(i + dims[0] * (j + dims[1] * k))] = float(
              headAt(grid.worldFromVoxel.transformPoint({double(i), double(j), double(k)})).first);
    });
    smoothVolume(headSignal_, gaussianKernel(spec_.spacingMm, grid));
  }
  struct Voxel {
    double baseline;
    bool blob;  ///< in the task's sphere
  };
  /// EPI voxel `posVoxel`'s signal; `headFromMoved`: with the head moved.
  Voxel voxelAt(Vec3 posVoxel, const Mat4* headFromMoved) const {
    Vec3 p = worldFromVoxel_.transformPoint(posVoxel);
    if (headFromMoved) p = headFromMoved->transformPoint(p);
    Voxel v{25.0, headAt(p).second};  // beyond the fine grid: the background
    sampleTrilinear(headSignal_, headSignal_.grid.voxelFromWorld.transformPoint(p), v.baseline);
    return v;
  }

  RealisticSpec spec_;
  const Volume& anatomy_;
  Random& random_;
  Mat4 worldFromVoxel_;
  std::vector<double> baseline_, noise_, sigma_, response_, frames_;
  std::vector<bool> inBlob_;
  Volume headSignal_;  ///< makeHead's
  std::vector<model::Event> events_;
};

void checkRealistic(const RealisticSpec& spec, const char* command) {
  if (!(spec.tsnr > 0) || spec.timePoints < 2 || !(spec.trSeconds > 0) || spec.boldPercent < 0)
    throw Error(std::string(command) +
                ": --tsnr, --tr and the run must be positive, --bold not negative");
  if (spec.dims[0] < 8 || spec.dims[1] < 8 || spec.dims[2] < 8 || spec.dims[0] > 512 ||
      spec.dims[1] > 512 || spec.dims[2] > 512 || !(spec.spacingMm >= 0.5 && spec.spacingMm <= 10))
    throw Error(std::string(command) +
                ": the grid must be 8 to 512 voxels along each axis, of "
                "0.5 to 10 mm");
}

void writeEventsTsv(const std::string& path, const std::vector<model::Event>& events) {
  std::string tsv = "onset\tduration\ttrial_type\n";
  for (const model::Event& e : events) {
    char row[64];
    std::snprintf(row, sizeof row, "%g\t%g\tmotor\n", e.onsetSeconds, e.durationSeconds);
    tsv += row;
  }
  io::writeFileAtomically(path, tsv);
}

std::string describe(const char* what, const RealisticSpec& spec, std::size_t blobVoxels,
                     std::uint64_t seed, const std::string& outDir) {
  char line[320];
  std::snprintf(line, sizeof line,
                "%s (tSNR %g, %g %% BOLD in %zu voxels of left motor cortex, AR(1) %g, seed "
                "%llu) in %s",
                what, spec.tsnr, spec.boldPercent, blobVoxels, spec.ar1,
                static_cast<unsigned long long>(seed), outDir.c_str());
  return line;
}

}  // namespace

std::string synthesizeRealistic(const RealisticSpec& spec, const std::string& outDir,
                                std::uint64_t seed, const std::string& anatomySource,
                                Warnings& warnings) {
  checkRealistic(spec, "synth --realistic");
  std::filesystem::create_directories(outDir);
  Random random(seed);
  const std::optional<Volume> source = anatomySourceVolume(anatomySource, warnings);
  DatasetShape shape = datasetShape(1);
  shape.name = "realistic run";
  Progress progress("synth", shape.anatDims[2] + spec.timePoints);
  const SyntheticAnatomy anatomy = makeAnatomy(shape, source, random, progress);
  io::writeNifti(outDir + "/anat.nii.gz", anatomy.spec, int16Bytes(anatomy.voxels));
  RealisticRun epi(spec, anatomy, random);
  const std::size_t perVolume = epi.perVolume();
  std::vector<float> run(perVolume * std::size_t(spec.timePoints));
  for (std::int64_t t = 0; t < spec.timePoints; ++t) {
    epi.next(t, nullptr, &run[std::size_t(t) * perVolume]);
    progress.update(shape.anatDims[2] + t + 1);
  }
  // int16 with a scale factor, as scanners write it.
  const float largest = *std::max_element(run.begin(), run.end());
  io::NiftiWriteSpec funcSpec;
  const auto& dims = epi.dims();
  funcSpec.dims = {dims[0], dims[1], dims[2], spec.timePoints};
  funcSpec.datatype = io::DataType::Int16;
  funcSpec.worldFromVoxel = epi.worldFromVoxel();
  funcSpec.repetitionTimeSeconds = spec.trSeconds;
  funcSpec.sclSlope = std::max(1e-6, double(largest) / 30000);
  funcSpec.description = "boldray synth --realistic";
  std::vector<std::int16_t> stored(run.size());
  for (std::size_t i = 0; i < run.size(); ++i) stored[i] = toInt16(run[i] / funcSpec.sclSlope);
  io::writeNifti(outDir + "/func.nii.gz", funcSpec, int16Bytes(stored));
  writeEventsTsv(outDir + "/events.tsv", epi.events());
  progress.finish();
  return describe("a realistic run", spec, epi.blobVoxels(), seed, outDir);
}

std::vector<RigidMotion> simulatedMotion(std::int64_t volumes, double motionMm,
                                         std::uint64_t seed) {
  std::vector<RigidMotion> motion(std::size_t(std::max<std::int64_t>(volumes, 0)));
  if (!(motionMm > 0) || volumes < 2) return motion;
  Random random(seed ^ 0x6d6f74696f6eull);  // a stream of its own: the run's noise is unchanged
  // The drift: each parameter a smooth course (a ramp and a slow wave) of a random direction,
  // the largest reaching motionMm (rotations motionMm / 50 rad: the same arc at 50 mm).
  std::array<double, 6> ramp{}, wave{};
  for (std::size_t p = 0; p < 6; ++p) {
    ramp[p] = random.uniform() * 2 - 1;
    wave[p] = 0.3 * (random.uniform() * 2 - 1);
  }
  // Three jerks, in the middle half of each third of the run: a step of half the drift's size.
  std::array<std::int64_t, 3> jerkAt{};
  std::array<std::array<double, 6>, 3> jerk{};
  for (std::size_t j = 0; j < 3; ++j) {
    jerkAt[j] = std::int64_t((double(j) + 0.25 + 0.5 * random.uniform()) * double(volumes) / 3);
    for (double& d : jerk[j]) d = 0.5 * (random.uniform() * 2 - 1);
  }
  for (std::int64_t t = 0; t < volumes; ++t) {
    const double s = double(t) / double(volumes - 1);
    std::array<double, 6> q{};
    for (std::size_t p = 0; p < 6; ++p) {
      q[p] = ramp[p] * s + wave[p] * std::sin(2 * std::numbers::pi * 1.5 * s);
      for (std::size_t j = 0; j < 3; ++j)
        if (t >= jerkAt[j]) q[p] += jerk[j][p];
      q[p] *= p < 3 ? motionMm : motionMm / 50;
    }
    motion[std::size_t(t)] = {{q[0], q[1], q[2]}, {q[3], q[4], q[5]}};
  }
  return motion;
}

std::string liveVolumeName(std::int64_t t) {
  char name[32];
  std::snprintf(name, sizeof name, "vol-%05lld.nii", static_cast<long long>(t));
  return name;
}

std::string synthesizeLive(const LiveSynthSpec& spec, const std::string& outDir, std::uint64_t seed,
                           const std::string& anatomySource, Warnings& warnings,
                           const std::function<void(std::int64_t)>& afterVolume) {
  const RealisticSpec& run = spec.run;
  checkRealistic(run, "synth --live");
  if (spec.motionMm < 0 || (spec.paceSeconds && !(*spec.paceSeconds >= 0)))
    throw Error("synth --live: --motion and --pace must not be negative");
  std::filesystem::create_directories(outDir);
  Random random(seed);
  const std::optional<Volume> source = anatomySourceVolume(anatomySource, warnings);
  DatasetShape shape = datasetShape(1);
  shape.name = "live run";
  Progress quiet("synth", shape.anatDims[2], 1e9);
  const SyntheticAnatomy anatomy = makeAnatomy(shape, source, random, quiet);
  io::writeNifti(outDir + "/anat.nii.gz", anatomy.spec, int16Bytes(anatomy.voxels));
  RealisticRun epi(run, anatomy, random);
  writeEventsTsv(outDir + "/events.tsv", epi.events());
  const std::vector<RigidMotion> motion = simulatedMotion(run.timePoints, spec.motionMm, seed);
  std::string tsv = "trans_x\ttrans_y\ttrans_z\trot_x\trot_y\trot_z\n";
  for (const RigidMotion& m : motion) {
    char row[160];
    std::snprintf(row, sizeof row, "%.6f\t%.6f\t%.6f\t%.8f\t%.8f\t%.8f\n", m.translationMm.x,
                  m.translationMm.y, m.translationMm.z, m.rotationRad.x, m.rotationRad.y,
                  m.rotationRad.z);
    tsv += row;
  }
  io::writeFileAtomically(outDir + "/motion.tsv", tsv);

  io::NiftiWriteSpec volumeSpec;
  const auto& dims = epi.dims();
  volumeSpec.dims = {dims[0], dims[1], dims[2]};
  volumeSpec.datatype = io::DataType::Int16;
  volumeSpec.worldFromVoxel = epi.worldFromVoxel();
  volumeSpec.repetitionTimeSeconds = run.trSeconds;
  volumeSpec.sclSlope = std::max(1e-6, epi.largestPossible() / 30000);
  volumeSpec.description = "boldray synth --live";
  const Vec3 centre = Grid::make({dims[0], dims[1], dims[2]}, epi.worldFromVoxel()).centreWorld();
  std::vector<float> volume(epi.perVolume());
  std::vector<std::int16_t> stored(volume.size());
  const double pace = spec.paceSeconds.value_or(run.trSeconds);
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t t = 0; t < run.timePoints; ++t) {
    const RigidMotion& m = motion[std::size_t(t)];
    const std::optional<Mat4> headFromMoved =
        m == RigidMotion{} ? std::nullopt : inverseAffine(m.movedFromReference(centre));
    epi.next(t, headFromMoved ? &*headFromMoved : nullptr, volume.data());
    for (std::size_t i = 0; i < volume.size(); ++i)
      stored[i] = toInt16(volume[i] / volumeSpec.sclSlope);
    std::this_thread::sleep_until(start + std::chrono::duration<double>(pace * double(t)));
    io::writeNifti(outDir + "/" + liveVolumeName(t), volumeSpec, int16Bytes(stored));
    if (afterVolume) afterVolume(t);
  }
  return describe("a live run", run, epi.blobVoxels(), seed, outDir) + ", " +
         std::to_string(run.timePoints) + " volumes" +
         (spec.motionMm > 0 ? ", head motion up to " + std::to_string(spec.motionMm) + " mm" : "");
}

}  // namespace boldray::engine
