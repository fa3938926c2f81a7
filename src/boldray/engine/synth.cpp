#include "boldray/engine/synth.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "boldray/engine/synth_parts.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/model/design.h"
#include "boldray/util/parallel.h"
#include "boldray/util/progress.h"
#include "boldray/volume/volume.h"

namespace boldray::engine {
namespace {

/// A head-like phantom in world mm when no real anatomy is installed: scalp shell, grey-matter
/// rim, white-matter core, ventricles.
double phantomValue(Vec3 p) {
  auto ellipsoid = [](Vec3 q, Vec3 c, Vec3 r) {
    const Vec3 d{(q.x - c.x) / r.x, (q.y - c.y) / r.y, (q.z - c.z) / r.z};
    return std::sqrt(dot(d, d));
  };
  const Vec3 c{0, -18, 18};
  const double head = ellipsoid(p, c, {78, 98, 80});
  if (head > 1.0) return 0;
  if (head > 0.93) return 700;  // scalp
  if (head > 0.88) return 0;    // skull (dark on T1)
  const double ventricle =
      std::min(ellipsoid(p, {-10, -10, 25}, {6, 22, 10}), ellipsoid(p, {10, -10, 25}, {6, 22, 10}));
  if (ventricle < 1.0) return 150;
  const double folds = 0.04 * std::sin(p.x * 0.25) * std::sin(p.y * 0.22) * std::sin(p.z * 0.27);
  return head + folds > 0.7 ? 420 : 620;  // grey rim, white core
}

/// SPM's canonical haemodynamic response (double gamma, peak ~5 s, undershoot ~15 s).
double haemodynamicResponse(double t) {
  if (t <= 0) return 0;
  auto gammaPdf = [](double x, double shape) {
    return std::exp((shape - 1) * std::log(x) - x - std::lgamma(shape));
  };
  return gammaPdf(t, 6) - gammaPdf(t, 16) / 6.0;
}

/// Block design convolved with the HRF, sampled at each TR, normalized to peak 1.
std::vector<double> blockResponse(std::int64_t n, double tr, double periodS, double onsetS,
                                  double durationS) {
  const double dt = 0.1;
  std::vector<double> out(static_cast<std::size_t>(n), 0.0);
  double peak = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * tr;
    double s = 0;
    for (double u = 0; u <= 32.0; u += dt) {
      const double when = std::fmod(t - u + 100 * periodS, periodS);
      if (t - u >= 0 && when >= onsetS && when < onsetS + durationS)
        s += haemodynamicResponse(u) * dt;
    }
    out[static_cast<std::size_t>(i)] = s;
    peak = std::max(peak, s);
  }
  if (peak > 0)
    for (double& v : out) v /= peak;
  return out;
}

struct Blob {
  Vec3 centreWorld;
  double sigmaMm;
  double amplitude;  // fraction of the baseline signal
  int task;          // 0: task A, 1: task B, 2: either (default-mode deactivation)
};

}  // namespace

DatasetShape datasetShape(int dataset) {
  if (dataset == 1) return {{64, 64, 24}, {3.75, 3.75, 5.0}, 126, 3.0, false, false, "dataset 1"};
  if (dataset == 2) return {{80, 80, 41}, {3.0, 3.0, 3.5}, 114, 2.5, false, false, "dataset 2"};
  throw Error("--dataset: " + std::to_string(dataset) + " is not 1 or 2");
}

std::vector<std::string> largeShapeNames() {
  return {"fmriprep", "hcp"};
}

DatasetShape largeShape(const std::string& name, io::DataType datatype) {
  // Both grids are centred on (0, -18, 18) mm, as the templates' boxes are.
  DatasetShape shape;
  if (name == "fmriprep")
    shape = {{97, 115, 97}, {2, 2, 2}, 200, 2.0, true, true, "fmriprep"};
  else if (name == "hcp")
    shape = {{91, 109, 91}, {2, 2, 2}, 1200, 0.72, true, false, "hcp"};
  else
    throw Error("--shape: '" + name + "' is not one of fmriprep, hcp");
  shape.datatype = datatype;
  return shape;
}

std::vector<std::string> largeDatatypeNames() {
  return {"int16", "float32", "float64"};
}

io::DataType largeDatatype(const std::string& name) {
  if (name == "int16") return io::DataType::Int16;
  if (name == "float32") return io::DataType::Float32;
  if (name == "float64") return io::DataType::Float64;
  throw Error("--datatype: '" + name + "' is not one of int16, float32, float64");
}

std::string synthesizeDataset(int dataset, const std::string& outDir, std::uint64_t seed,
                              const std::string& anatomySource, Warnings& warnings) {
  return synthesizeDataset(datasetShape(dataset), outDir, seed, anatomySource, warnings);
}

SyntheticAnatomy makeAnatomy(const DatasetShape& shape, const std::optional<Volume>& source,
                             Random& random, Progress& progress) {
  const std::int64_t* dims = shape.anatDims;
  const Mat4 worldFromVoxel = storageWorldFromVoxel(dims, shape.anatSpacingMm, kBrainCentreWorld);
  SyntheticAnatomy out;
  out.voxels.resize(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]));
  for (std::int64_t k = 0, i = 0; k < dims[2]; ++k) {
    for (std::int64_t y = 0; y < dims[1]; ++y)
      for (std::int64_t x = 0; x < dims[0]; ++x, ++i) {
        const Vec3 posWorld = worldFromVoxel.transformPoint(
            {static_cast<double>(x), static_cast<double>(y), static_cast<double>(k)});
        double v = 0;
        if (source) {
          if (!sampleTrilinear(*source, source->grid.voxelFromWorld.transformPoint(posWorld), v))
            v = 0;
          v *= 4.0;  // uint8 0..255 → a T1-like int16 range 0..1020
        } else {
          v = phantomValue(posWorld);
        }
        if (v > 0) v += 6.0 * random.normal();
        out.voxels[static_cast<std::size_t>(i)] = toInt16(std::max(0.0, v));
      }
    progress.update(k + 1);
  }
  out.spec.dims = {dims[0], dims[1], dims[2]};
  out.spec.datatype = io::DataType::Int16;
  out.spec.worldFromVoxel = worldFromVoxel;
  out.spec.description = "boldray synth " + shape.name + " anatomy";
  out.volume.grid = Grid::make({dims[0], dims[1], dims[2]}, worldFromVoxel);
  out.volume.voxels.assign(out.voxels.begin(), out.voxels.end());
  return out;
}

namespace {

/// Writes `shape`'s run over `anatomy` to `path`, with `headerTrSeconds` in pixdim[4]. The paper's
/// runs take their noise from `random`; template-grid ones from a stream per time point made
/// from `seed`.
void writeRun(const DatasetShape& shape, const Volume& anatVolume, const std::string& path,
              Random& random, std::uint64_t seed, double headerTrSeconds, Progress& progress) {
  const std::int64_t progressBase = shape.anatDims[2];
  // Functional: baseline = smoothed anatomy in EPI contrast, activation blobs, noise.
  // The paper's runs sit a little off the anatomy's centre, as a scanner's slab does; the
  // real-size ones on their template's grid.
  const Vec3 funcCentreWorld =
      shape.templateGrid ? kBrainCentreWorld : kBrainCentreWorld + Vec3{1.5, -2.0, 4.0};
  const Mat4 funcWorldFromVoxel =
      storageWorldFromVoxel(shape.funcDims, shape.funcSpacingMm, funcCentreWorld, shape.rasStorage);
  const std::int64_t nx = shape.funcDims[0], ny = shape.funcDims[1], nz = shape.funcDims[2];
  const std::size_t perVolume = static_cast<std::size_t>(nx * ny * nz);
  std::vector<double> baseline(perVolume, 0.0);
  std::vector<Vec3> positions(perVolume);
  for (std::int64_t k = 0, i = 0; k < nz; ++k)
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x, ++i) {
        const Vec3 posVoxel{static_cast<double>(x), static_cast<double>(y), static_cast<double>(k)};
        positions[i] = funcWorldFromVoxel.transformPoint(posVoxel);
        // Box filter over the functional voxel: 3×3×3 anatomy samples.
        double sum = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const Vec3 p =
                  funcWorldFromVoxel.transformPoint(posVoxel + Vec3{dx / 3.0, dy / 3.0, dz / 3.0});
              double v = 0;
              if (sampleTrilinear(anatVolume, anatVolume.grid.voxelFromWorld.transformPoint(p), v))
                sum += v;
            }
        const double a = sum / 27.0;
        baseline[i] = a > 80 ? 450.0 + 0.6 * a : 25.0;
      }
  // Task A (left hand + vision) in 30 s blocks every 120 s from 30 s; task B (right hand +
  // vision) from 90 s; the default-mode region deactivates during either task.
  const std::vector<Blob> blobs = {
      {{-38, -22, 56}, 6.0, 0.05, 1},  // left motor cortex: right-hand task
      {{38, -22, 56}, 6.0, 0.05, 0},   // right motor cortex: left-hand task
      {{-12, -88, 6}, 7.0, 0.04, 2},   // visual cortex, both tasks
      {{12, -88, 6}, 7.0, 0.04, 2},
      {{0, -55, 28}, 8.0, -0.03, 2},  // posterior cingulate (default mode): deactivation
  };
  const double tr = shape.trSeconds;
  const std::vector<double> responseA = blockResponse(shape.timePoints, tr, 120, 30, 30);
  const std::vector<double> responseB = blockResponse(shape.timePoints, tr, 120, 90, 30);
  std::vector<double> responseEither(responseA.size());
  for (std::size_t t = 0; t < responseA.size(); ++t)
    responseEither[t] = std::max(responseA[t], responseB[t]);
  std::vector<std::vector<double>> weights(blobs.size(), std::vector<double>(perVolume));
  for (std::size_t b = 0; b < blobs.size(); ++b)
    for (std::size_t i = 0; i < perVolume; ++i) {
      const double d = length(positions[i] - blobs[b].centreWorld) / blobs[b].sigmaMm;
      weights[b][i] = baseline[i] > 100 ? blobs[b].amplitude * std::exp(-0.5 * d * d) : 0.0;
    }
  // One time point's voxels: baseline × (1 + response) + noise, from `random`.
  const auto makeTimePoint = [&](std::int64_t t, Random& noise, auto* out) {
    const auto tt = static_cast<std::size_t>(t);
    for (std::size_t i = 0; i < perVolume; ++i) {
      double change = 0;
      for (std::size_t b = 0; b < blobs.size(); ++b) {
        const double r = blobs[b].task == 0   ? responseA[tt]
                         : blobs[b].task == 1 ? responseB[tt]
                                              : responseEither[tt];
        change += weights[b][i] * r;
      }
      const double noiseSigma = baseline[i] > 100 ? 0.005 * baseline[i] : 3.0;
      const double v = baseline[i] * (1 + change) + noiseSigma * noise.normal();
      // Pipelines' outputs are zero outside the brain (masked, resampled from a box).
      using Out = std::remove_pointer_t<decltype(out)>;
      const double kept = !shape.templateGrid || baseline[i] > 100 ? v : 0.0;
      if constexpr (std::is_same_v<Out, std::int16_t>)
        out[i] = toInt16(kept);
      else
        out[i] = static_cast<Out>(kept);
    }
  };
  io::NiftiWriteSpec funcSpec;
  funcSpec.dims = {nx, ny, nz, shape.timePoints};
  funcSpec.datatype = shape.templateGrid ? shape.datatype : io::DataType::Int16;
  funcSpec.worldFromVoxel = funcWorldFromVoxel;
  funcSpec.repetitionTimeSeconds = headerTrSeconds;
  funcSpec.description = "boldray synth " + shape.name + " BOLD";
  if (!shape.templateGrid) {
    // The paper's runs: one stream of random numbers, as they have always been made.
    std::vector<std::int16_t> func(perVolume * static_cast<std::size_t>(shape.timePoints));
    for (std::int64_t t = 0; t < shape.timePoints; ++t) {
      makeTimePoint(t, random, func.data() + static_cast<std::size_t>(t) * perVolume);
      progress.update(progressBase + t + 1);
    }
    io::writeNifti(path, funcSpec, int16Bytes(func));
    return;
  }
  // Real-size runs: a stream of random numbers per time point, made in batches on all cores
  // and compressed as they come (an HCP run is 4.3 GB: never held whole).
  io::NiftiStreamWriter writer(path, funcSpec, 1);
  constexpr std::int64_t kBatch = 16;
  const auto bytesPerVoxel = static_cast<std::size_t>(io::bytesPerVoxel(funcSpec.datatype));
  std::vector<std::uint8_t> batch(perVolume * kBatch * bytesPerVoxel);
  for (std::int64_t first = 0; first < shape.timePoints; first += kBatch) {
    const std::int64_t n = std::min(kBatch, shape.timePoints - first);
    parallel::forEach(std::int64_t{0}, n, [&](std::int64_t j) {
      Random own(seed * 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(first + j) + 1);
      std::uint8_t* out = batch.data() + static_cast<std::size_t>(j) * perVolume * bytesPerVoxel;
      if (funcSpec.datatype == io::DataType::Int16)
        makeTimePoint(first + j, own, reinterpret_cast<std::int16_t*>(out));
      else if (funcSpec.datatype == io::DataType::Float64)
        makeTimePoint(first + j, own, reinterpret_cast<double*>(out));
      else
        makeTimePoint(first + j, own, reinterpret_cast<float*>(out));
    });
    writer.append({batch.data(), static_cast<std::size_t>(n) * perVolume * bytesPerVoxel});
    progress.update(progressBase + first + n);
  }
  writer.commit();
}

}  // namespace

std::optional<Volume> anatomySourceVolume(const std::string& anatomySource, Warnings& warnings) {
  if (anatomySource.empty() || !io::fileExists(anatomySource)) return std::nullopt;
  return loadStructuralVolume(anatomySource, warnings);
}

std::string synthesizeDataset(const DatasetShape& shape, const std::string& outDir,
                              std::uint64_t seed, const std::string& anatomySource,
                              Warnings& warnings) {
  std::filesystem::create_directories(outDir);
  Random random(seed);
  const std::optional<Volume> source = anatomySourceVolume(anatomySource, warnings);
  Progress progress("synth", shape.anatDims[2] + shape.timePoints);
  const SyntheticAnatomy anatomy = makeAnatomy(shape, source, random, progress);
  io::writeNifti(outDir + "/anat.nii.gz", anatomy.spec, int16Bytes(anatomy.voxels));
  writeRun(shape, anatomy.volume, outDir + "/func.nii.gz", random, seed, shape.trSeconds, progress);
  progress.finish();
  return shape.name + " (anatomy from " + (source ? anatomySource : "phantom") + ", seed " +
         std::to_string(seed) + ") in " + outDir;
}

DatasetShape bidsShape() {
  DatasetShape shape{{64, 64, 32}, {3.5, 3.5, 4.0}, 80, 2.0, false, false, "bids"};
  const std::int64_t anatDims[3] = {160, 192, 160};
  std::copy(anatDims, anatDims + 3, shape.anatDims);
  std::fill(shape.anatSpacingMm, shape.anatSpacingMm + 3, 1.0);
  return shape;
}

namespace {

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw Error(path.string() + ": cannot write");
}

/// The events of the synthetic runs' design (writeRun's blocks: task A from 30 s every 120 s,
/// task B from 90 s, 30 s each), as BIDS events.tsv rows.
std::string motorEventsTsv(double runSeconds) {
  std::string tsv = "onset\tduration\ttrial_type\n";
  for (double onset = 30; onset < runSeconds; onset += 60) {
    const bool left = std::fmod(onset - 30, 120) == 0;
    tsv += std::to_string(static_cast<int>(onset)) + "\t30\t" +
           (left ? "left_hand" : "right_hand") + "\n";
  }
  return tsv;
}

/// Cuts `path` to 60 % of its size: a transfer that stopped half way.
void truncateFile(const std::filesystem::path& path) {
  std::filesystem::resize_file(path, std::filesystem::file_size(path) * 6 / 10);
}

}  // namespace

std::string synthesizeBids(const BidsSynthSpec& spec, Warnings& warnings) {
  namespace fs = std::filesystem;
  if (spec.subjects < 1 || spec.subjects > 999) throw Error("--subjects: give 1 to 999");
  if (spec.sessions < 0 || spec.sessions > 99) throw Error("--sessions: give 0 to 99");
  if (spec.runs < 1 || spec.runs > 99) throw Error("--runs: give 1 to 99");
  const fs::path root = spec.root;
  const DatasetShape shape = bidsShape();
  const std::optional<Volume> source = anatomySourceVolume(spec.anatomySource, warnings);
  writeText(root / "dataset_description.json",
            nlohmann::json{{"Name", "boldray synthetic study"},
                           {"BIDSVersion", "1.8.0"},
                           {"DatasetType", "raw"},
                           {"GeneratedBy", {{{"Name", "boldray synth"}}}}}
                    .dump(2) +
                "\n");
  std::string participants = "participant_id\n";
  const int sessions = std::max(spec.sessions, 1);
  Progress progress("synth --bids", std::int64_t{spec.subjects} * sessions);
  for (int subject = 1; subject <= spec.subjects; ++subject) {
    char label[16];
    std::snprintf(label, sizeof label, "sub-%02d", subject);
    participants += std::string(label) + "\n";
    for (int session = 1; session <= sessions; ++session) {
      fs::path dir = root / label;
      std::string prefix = label;
      if (spec.sessions > 0) {
        dir /= "ses-" + std::to_string(session);
        prefix += "_ses-" + std::to_string(session);
      }
      Random random(spec.seed * 1000003 + static_cast<std::uint64_t>(subject) * 101 +
                    static_cast<std::uint64_t>(session));
      Progress quiet("", 0, 1e9);  // the study's bar is the one shown
      const SyntheticAnatomy anatomy = makeAnatomy(shape, source, random, quiet);
      fs::create_directories(dir / "anat");
      io::writeNifti((dir / "anat" / (prefix + "_T1w.nii.gz")).string(), anatomy.spec,
                     int16Bytes(anatomy.voxels));
      for (int run = 1; run <= spec.runs; ++run) {
        const std::string stem = prefix + "_task-motor" +
                                 (spec.runs > 1 ? "_run-" + std::to_string(run) : std::string());
        const bool lastRun = session == sessions && run == spec.runs;
        const bool noHeaderTr = spec.oddCases && lastRun && subject == 1;
        const bool noEvents = spec.oddCases && lastRun && subject == 2;
        const bool truncated = spec.oddCases && lastRun && subject == 3;
        fs::create_directories(dir / "func");
        const fs::path bold = dir / "func" / (stem + "_bold.nii.gz");
        writeRun(shape, anatomy.volume, bold.string(), random, spec.seed,
                 noHeaderTr ? 0.0 : shape.trSeconds, quiet);
        if (truncated) truncateFile(bold);
        writeText(
            dir / "func" / (stem + "_bold.json"),
            nlohmann::json{{"RepetitionTime", shape.trSeconds}, {"TaskName", "motor"}}.dump(2) +
                "\n");
        if (!noEvents)
          writeText(dir / "func" / (stem + "_events.tsv"),
                    motorEventsTsv(shape.trSeconds * static_cast<double>(shape.timePoints)));
      }
      progress.update(std::int64_t{subject - 1} * sessions + session);
    }
  }
  writeText(root / "participants.tsv", participants);
  progress.finish();
  const int runs = spec.subjects * sessions * spec.runs;
  return "a BIDS dataset of " + std::to_string(spec.subjects) + " subjects, " +
         std::to_string(runs) + " runs (anatomy from " + (source ? spec.anatomySource : "phantom") +
         (spec.oddCases ? ", with the odd cases" : "") + ") in " + spec.root;
}

}  // namespace boldray::engine
