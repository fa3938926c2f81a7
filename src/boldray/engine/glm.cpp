#include "boldray/engine/glm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/volume/functional_series.h"
#include "boldray/volume/statistics.h"

namespace boldray::engine {
namespace {

/// The events of the options: the file's, or the block design's.
std::vector<model::Event> eventsOf(const GlmOptions& o, double runSeconds, Warnings& warnings) {
  if (!o.eventsPath.empty() && !o.blocks.empty())
    throw Error("--events and --blocks: give one of them");
  if (!o.blocks.empty()) {
    if (o.blocks.size() < 2 || o.blocks.size() > 3)
      throw Error("--blocks takes REST,TASK or REST,TASK,OFFSET (seconds)");
    return model::blockEvents(o.blocks[0], o.blocks[1], o.blocks.size() > 2 ? o.blocks[2] : 0,
                              runSeconds);
  }
  if (o.eventsPath.empty()) throw Error("a model needs --events FILE or --blocks REST,TASK");
  std::vector<model::Event> events = model::readEventsTsv(o.eventsPath);
  model::warnEventsPastTheEnd(events, runSeconds, o.eventsPath, warnings);
  return events;
}

/// Voxel indices whose value is at least `fraction` of the 98th percentile of the non-zero ones.
std::vector<std::int64_t> voxelsAbove(const std::vector<float>& values, double fraction,
                                      const std::vector<std::int64_t>* among = nullptr) {
  std::vector<float> of;
  if (among)
    for (std::int64_t i : *among) of.push_back(values[std::size_t(i)]);
  const std::vector<double> p98 =
      percentilesOfNonZero(std::span<const float>(among ? of : values), std::vector<double>{0.98});
  const double floor = fraction * p98[0];
  std::vector<std::int64_t> voxels;
  const auto consider = [&](std::int64_t i) {
    const float v = values[std::size_t(i)];
    if (std::isfinite(v) && v > 0 && v >= floor) voxels.push_back(i);
  };
  if (among)
    for (std::int64_t i : *among) consider(i);
  else
    for (std::int64_t i = 0; i < std::int64_t(values.size()); ++i) consider(i);
  return voxels;
}

/// The fit at the voxels of `keep` (a subset of its own, ascending).
model::GlmFit keepVoxels(const model::GlmFit& fit, const std::vector<std::int64_t>& keep) {
  model::GlmFit out = fit;
  out.voxels = keep;
  out.beta.clear();
  out.sigma2.clear();
  out.rho.clear();
  out.mean.clear();
  out.bin.clear();
  std::size_t k = 0;
  for (std::int64_t voxel : keep) {
    while (fit.voxels[k] != voxel) ++k;
    out.beta.insert(out.beta.end(), fit.beta.begin() + std::ptrdiff_t(k * fit.regressors),
                    fit.beta.begin() + std::ptrdiff_t((k + 1) * fit.regressors));
    out.sigma2.push_back(fit.sigma2[k]);
    out.rho.push_back(fit.rho[k]);
    out.mean.push_back(fit.mean[k]);
    out.bin.push_back(fit.bin[k]);
  }
  return out;
}

std::string runPrefix(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  for (const char* ext : {".nii.gz", ".nii"})
    if (name.size() > std::strlen(ext) && name.ends_with(ext))
      name.resize(name.size() - std::strlen(ext));
  if (name.ends_with("_bold")) name.resize(name.size() - 5);
  return name;
}

}  // namespace

Volume GlmResult::volumeOf(const std::vector<float>& values) const {
  Volume v;
  v.grid = grid;
  v.voxels.assign(std::size_t(grid.voxelCount()), 0.0f);
  for (std::size_t k = 0; k < fit.voxels.size(); ++k)
    v.voxels[std::size_t(fit.voxels[k])] = values[k];
  return v;
}

GlmResult fitGlm(const GlmOptions& o) {
  GlmResult r;
  if (o.funcPath.empty()) throw Error("a model needs a run (--func FILE)");
  FunctionalSeries run =
      FunctionalSeries::load(io::NiftiSource(o.funcPath), TimePointStorage::OnDemand, r.warnings);
  if (o.repetitionTimeSeconds) {
    if (!(*o.repetitionTimeSeconds > 0)) throw Error("--tr must be more than 0 s");
    run.setRepetitionTimeSeconds(*o.repetitionTimeSeconds);
  }
  r.repetitionTimeSeconds = run.repetitionTimeSeconds();
  if (!(r.repetitionTimeSeconds > 0))
    throw Error(o.funcPath + ": pixdim[4] (the TR) is 0: give --tr SECONDS");
  if (run.timePoints() < 2) throw Error(o.funcPath + ": one volume: a model needs a run");
  r.grid = run.grid();
  const double runSeconds = double(run.timePoints()) * r.repetitionTimeSeconds;
  const model::Confounds confounds =
      o.confoundsPath.empty()
          ? model::Confounds{}
          : model::readConfounds(o.confoundsPath, o.confoundColumns, run.timePoints());
  r.design = model::makeDesign(eventsOf(o, runSeconds, r.warnings), run.timePoints(),
                               r.repetitionTimeSeconds, o.design, confounds);
  for (std::size_t c = 0; c < r.design.columnCount(); ++c)
    if (r.design.kinds[c] == model::ColumnKind::Task &&
        *std::max_element(r.design.columns[c].begin(), r.design.columns[c].end()) == 0)
      r.warnings.push_back(o.eventsPath + ": trial type '" + r.design.names[c] +
                           "' has no event within the run");
  // One pass over the run, in order; the sums kept for the voxels the first volume shows.
  Volume volume;
  run.convertInto(0, volume);
  model::GlmAccumulator accumulator(r.design, voxelsAbove(volume.voxels, 0.1));
  for (std::int64_t t = 0; t < run.timePoints(); ++t) {
    if (t > 0) run.convertInto(t, volume);
    accumulator.add(t, volume.voxels.data());
  }
  const model::GlmFit all = accumulator.fit(o.noise);
  std::vector<float> mean(std::size_t(r.grid.voxelCount()), 0.0f);
  for (std::size_t k = 0; k < all.voxels.size(); ++k)
    mean[std::size_t(all.voxels[k])] = all.mean[k];
  r.fit = keepVoxels(all, voxelsAbove(mean, 0.2, &all.voxels));
  if (r.fit.voxels.empty()) throw Error(o.funcPath + ": no voxel is bright enough to be brain");
  std::vector<std::string> expressions = o.contrasts;
  if (expressions.empty()) expressions.push_back(r.design.names.front());
  for (const std::string& e : expressions) {
    GlmContrast c;
    c.expression = e;
    c.label = model::contrastLabel(e);
    c.weights = model::contrastWeights(e, r.design);
    c.maps = model::contrastMaps(r.fit, c.weights);
    r.contrasts.push_back(std::move(c));
  }
  return r;
}

std::vector<std::string> writeGlmOutputs(const GlmResult& r, const GlmOptions& o,
                                         const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string prefix = dir + "/" + runPrefix(o.funcPath);
  std::vector<std::string> written;
  io::NiftiWriteSpec spec;
  spec.dims = {r.grid.dims[0], r.grid.dims[1], r.grid.dims[2]};
  spec.datatype = io::DataType::Float32;
  spec.worldFromVoxel = r.grid.worldFromVoxel;
  spec.qformCode = spec.sformCode = r.grid.transformCode > 0 ? r.grid.transformCode : 1;
  for (const GlmContrast& c : r.contrasts) {
    const std::pair<const char*, const std::vector<float>*> stats[] = {
        {"effect", &c.maps.effect}, {"variance", &c.maps.variance},
        {"t", &c.maps.t},           {"z", &c.maps.z},
        {"p", &c.maps.p},           {"psc", &c.maps.percentSignalChange}};
    for (const auto& [stat, values] : stats) {
      const Volume v = r.volumeOf(*values);
      spec.description = std::string("boldray glm ") + stat + " of " + c.expression;
      const std::string path =
          prefix + "_contrast-" + c.label + "_stat-" + stat + "_statmap.nii.gz";
      io::writeNifti(path, spec,
                     std::span(reinterpret_cast<const std::uint8_t*>(v.voxels.data()),
                               v.voxels.size() * sizeof(float)));
      written.push_back(path);
    }
  }
  model::writeDesignTsv(prefix + "_design.tsv", r.design);
  written.push_back(prefix + "_design.tsv");
  nlohmann::json contrasts = nlohmann::json::array();
  for (const GlmContrast& c : r.contrasts)
    contrasts.push_back({{"expression", c.expression}, {"label", c.label}, {"weights", c.weights}});
  const nlohmann::json model = {
      {"Run", o.funcPath},
      {"Events", o.eventsPath.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.eventsPath)},
      {"Blocks", o.blocks},
      {"Confounds",
       o.confoundsPath.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.confoundsPath)},
      {"RepetitionTime", r.repetitionTimeSeconds},
      {"HRF", model::hrfName(o.design.hrf)},
      {"Oversampling", o.design.oversampling},
      {"SliceTimeRef", o.design.sliceTimeRef},
      {"Drift", model::driftNames()[std::size_t(o.design.drift)]},
      {"HighPassHz", o.design.highPassHz},
      {"DriftOrder", o.design.driftOrder},
      {"NoiseModel", model::noiseModelNames()[std::size_t(o.noise)]},
      {"Regressors", r.design.names},
      {"DegreesOfFreedom", r.fit.degreesOfFreedom()},
      {"MaskVoxels", r.fit.voxels.size()},
      {"Mask", "mean of the run at least 0.2 x its 98th percentile"},
      {"Contrasts", contrasts}};
  io::writeFileAtomically(prefix + "_model.json", model.dump(2) + "\n");
  written.push_back(prefix + "_model.json");
  return written;
}

}  // namespace boldray::engine
