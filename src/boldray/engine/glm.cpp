#include "boldray/engine/glm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/util/parallel.h"
#include "boldray/volume/functional_series.h"
#include "boldray/volume/statistics.h"

namespace boldray::engine {
namespace {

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

GlmOptions glmOptionsOf(const LoadOptions& load) {
  GlmOptions o;
  o.funcPath = functionalSource(load).path;
  o.eventsPath = load.eventsPath;
  o.blocks = load.blocks;
  o.repetitionTimeSeconds = load.repetitionTimeSeconds;
  o.model = load.model;
  o.clusters = load.clusters;
  return o;
}

GlmContrast makeContrast(const std::string& expression, const model::DesignMatrix& design,
                         const model::GlmFit& fit) {
  GlmContrast c;
  c.expression = expression;
  c.label = model::contrastLabel(expression);
  c.rows = model::contrastRows(expression, design);
  c.maps =
      c.rows.size() == 1 ? model::contrastMaps(fit, c.rows[0]) : model::fContrastMaps(fit, c.rows);
  return c;
}

std::vector<std::pair<std::string, const std::vector<float>*>> statMaps(
    const model::ContrastMaps& m) {
  if (m.rows > 1) return {{"F", &m.f}, {"z", &m.z}, {"p", &m.p}};  // as nilearn's and FSL's
  return {{"effect", &m.effect}, {"variance", &m.variance},      {"t", &m.t}, {"z", &m.z},
          {"p", &m.p},           {"psc", &m.percentSignalChange}};
}

std::vector<float> thresholdedZ(const GlmResult& r, const GlmContrast& c,
                                const model::HeightThreshold& height, const ClusterSpec& clusters) {
  std::vector<float> z(c.maps.z.size(), 0.0f);
  for (std::int64_t k : shownVoxels(r, c, height, clusters).voxels)
    z[std::size_t(k)] = c.maps.z[std::size_t(k)];
  return z;
}

std::vector<model::Event> modelEvents(const GlmOptions& o, double runSeconds, Warnings& warnings) {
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

std::vector<std::int64_t> voxelsAbove(const std::vector<float>& values, double fraction,
                                      const std::vector<std::int64_t>* among) {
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

std::vector<std::int64_t> voxelsOfMask(const std::string& path, const Grid& run) {
  Warnings ignored;
  const Volume mask = loadStructuralVolume(io::NiftiSource(path), ignored, {});
  const auto& d = mask.grid.dims;
  const auto& e = run.dims;
  if (d != e)
    throw Error(path + ": dim[1..3] " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
                std::to_string(d[2]) + " is not the run's " + std::to_string(e[0]) + "x" +
                std::to_string(e[1]) + "x" + std::to_string(e[2]) + " (a mask on the run's grid)");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (std::abs(mask.grid.worldFromVoxel.m[r][c] - run.worldFromVoxel.m[r][c]) > 1e-3)
        throw Error(path +
                    ": its sform/qform places it elsewhere than the run (a mask on the "
                    "run's grid)");
  std::vector<std::int64_t> voxels;
  for (std::size_t i = 0; i < mask.voxels.size(); ++i)
    if (mask.voxels[i] != 0 && std::isfinite(mask.voxels[i])) voxels.push_back(std::int64_t(i));
  if (voxels.empty()) throw Error(path + ": the mask has no non-zero voxel");
  return voxels;
}

std::function<void(std::vector<double>&)> maskedSmoothing(double fwhmMm, const Grid& grid,
                                                          const std::vector<std::int64_t>& voxels) {
  const GaussianKernel kernel = gaussianKernel(fwhmMm, grid);
  if (kernel.empty()) return {};
  return [kernel, grid, &voxels](std::vector<double>& values) {
    Volume value, weight;
    value.grid = weight.grid = grid;
    value.voxels.assign(std::size_t(grid.voxelCount()), 0.0f);
    weight.voxels = value.voxels;
    for (std::size_t k = 0; k < voxels.size(); ++k) {
      value.voxels[std::size_t(voxels[k])] = float(values[k]);
      weight.voxels[std::size_t(voxels[k])] = 1;
    }
    smoothVolume(value, kernel);
    smoothVolume(weight, kernel);
    for (std::size_t k = 0; k < voxels.size(); ++k)
      values[k] = double(value.voxels[std::size_t(voxels[k])]) /
                  double(weight.voxels[std::size_t(voxels[k])]);
  };
}

GlmResult fitGlm(const GlmOptions& o) {
  Warnings warnings;
  if (o.funcPath.empty()) throw Error("a model needs a run (--func FILE)");
  FunctionalSeries run =
      FunctionalSeries::load(io::NiftiSource(o.funcPath), TimePointStorage::OnDemand, warnings);
  if (o.repetitionTimeSeconds) {
    if (!(*o.repetitionTimeSeconds > 0)) throw Error("--tr must be more than 0 s");
    run.setRepetitionTimeSeconds(*o.repetitionTimeSeconds);
  }
  GlmResult r = fitGlm(run, o);
  r.warnings.insert(r.warnings.begin(), warnings.begin(), warnings.end());
  return r;
}

GlmResult fitGlm(const FunctionalSeries& run, const GlmOptions& o) {
  GlmResult r;
  const ModelOptions& m = o.model;
  r.repetitionTimeSeconds = run.repetitionTimeSeconds();
  if (!(r.repetitionTimeSeconds > 0))
    throw Error(o.funcPath + ": pixdim[4] (the TR) is 0: give --tr SECONDS");
  if (run.timePoints() < 2) throw Error(o.funcPath + ": one volume: a model needs a run");
  r.grid = run.grid();
  const double runSeconds = double(run.timePoints()) * r.repetitionTimeSeconds;
  const model::Confounds confounds =
      m.confoundsPath.empty()
          ? model::Confounds{}
          : model::readConfounds(m.confoundsPath, m.confoundColumns, run.timePoints());
  r.events = modelEvents(o, runSeconds, r.warnings);
  r.design =
      model::makeDesign(r.events, run.timePoints(), r.repetitionTimeSeconds, m.design, confounds);
  for (std::size_t c = 0; c < r.design.columnCount(); ++c)
    if (r.design.kinds[c] == model::ColumnKind::Task &&
        *std::max_element(r.design.columns[c].begin(), r.design.columns[c].end()) == 0)
      r.warnings.push_back(o.eventsPath + ": trial type '" + r.design.names[c] +
                           "' has no event within the run");
  const std::optional<std::vector<std::int64_t>> maskVoxels =
      m.maskPath.empty() ? std::nullopt : std::optional(voxelsOfMask(m.maskPath, r.grid));
  const GaussianKernel smoothing = gaussianKernel(m.smoothFwhmMm, r.grid);
  // One pass over the run, in order; the sums kept for the mask's voxels, or for those the
  // first volume shows. The next time point is read (inflated, converted, smoothed) while this
  // one is added: reading is one thread's work, so the sums take the other core.
  std::array<Volume, 2> volumes;
  const auto read = [&](std::int64_t t, Volume& into) {
    run.convertInto(t, into);
    smoothVolume(into, smoothing);
  };
  read(0, volumes[0]);
  model::GlmAccumulator accumulator(
      r.design, maskVoxels ? *maskVoxels : voxelsAbove(volumes[0].voxels, 0.1), r.grid.dims);
  for (std::int64_t t = 0; t < run.timePoints(); ++t) {
    parallel::TaskGroup next;
    if (t + 1 < run.timePoints())
      next.run([&, t] { read(t + 1, volumes[std::size_t((t + 1) % 2)]); });
    accumulator.add(t, volumes[std::size_t(t % 2)].voxels.data());
    next.wait();
  }
  const model::GlmFit all = accumulator.fit(
      m.noise, {.smooth = maskedSmoothing(m.arSmoothFwhmMm, r.grid, accumulator.voxels())});
  std::vector<float> mean(std::size_t(r.grid.voxelCount()), 0.0f);
  for (std::size_t k = 0; k < all.voxels.size(); ++k)
    mean[std::size_t(all.voxels[k])] = all.mean[k];
  // A mask's voxels are kept where the run has signal (% signal change divides by the mean).
  r.fit = keepVoxels(
      all, maskVoxels ? voxelsAbove(mean, 0, &all.voxels) : voxelsAbove(mean, 0.2, &all.voxels));
  if (maskVoxels && r.fit.voxels.size() < maskVoxels->size())
    r.warnings.push_back(m.maskPath + ": " +
                         std::to_string(maskVoxels->size() - r.fit.voxels.size()) +
                         " of its voxels have no signal in the run: left out of the fit");
  if (r.fit.voxels.empty())
    throw Error(maskVoxels ? m.maskPath + ": none of its voxels has signal in the run"
                           : o.funcPath + ": no voxel is bright enough to be brain");
  std::vector<std::string> expressions = m.contrasts;
  if (expressions.empty()) expressions.push_back(r.design.names.front());
  for (const std::string& e : expressions) {
    r.contrasts.push_back(makeContrast(e, r.design, r.fit));
  }
  return r;
}

std::string glmOutputPrefix(const GlmOptions& o, const std::string& dir) {
  return dir + "/" + runPrefix(o.funcPath);
}

std::vector<std::string> writeGlmOutputs(const GlmResult& r, const GlmOptions& o,
                                         const std::string& dir) {
  const ModelOptions& m = o.model;
  std::filesystem::create_directories(dir);
  const std::string prefix = glmOutputPrefix(o, dir);
  std::vector<std::string> written;
  io::NiftiWriteSpec spec;
  spec.dims = {r.grid.dims[0], r.grid.dims[1], r.grid.dims[2]};
  spec.datatype = io::DataType::Float32;
  spec.worldFromVoxel = r.grid.worldFromVoxel;
  spec.qformCode = spec.sformCode = r.grid.transformCode > 0 ? r.grid.transformCode : 1;
  const auto writeMap = [&](const GlmContrast& c, const std::string& stat,
                            const std::vector<float>& values, const std::string& what) {
    const Volume v = r.volumeOf(values);
    spec.description = "boldray glm " + what + " of " + c.expression;
    const std::string path = prefix + "_contrast-" + c.label + "_stat-" + stat + "_statmap.nii.gz";
    io::writeNifti(path, spec,
                   std::span(reinterpret_cast<const std::uint8_t*>(v.voxels.data()),
                             v.voxels.size() * sizeof(float)));
    written.push_back(path);
  };
  for (const GlmContrast& c : r.contrasts) {
    for (const auto& [stat, values] : statMaps(c.maps)) writeMap(c, stat, *values, stat);
    writeMap(c, "z_desc-thresholded", thresholdedZ(r, c, heightThreshold(m), o.clusters),
             "thresholded z");
  }
  model::writeDesignTsv(prefix + "_design.tsv", r.design);
  written.push_back(prefix + "_design.tsv");
  nlohmann::json contrasts = nlohmann::json::array();
  for (const GlmContrast& c : r.contrasts)
    contrasts.push_back(
        {{"expression", c.expression},
         {"label", c.label},
         {"weights", c.rows.size() == 1 ? nlohmann::json(c.rows[0]) : nlohmann::json(c.rows)},
         {"type", c.rows.size() == 1 ? "t" : "F"}});
  const nlohmann::json model = {
      {"Run", o.funcPath},
      {"Events", o.eventsPath.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.eventsPath)},
      {"Blocks", o.blocks},
      {"Confounds",
       m.confoundsPath.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.confoundsPath)},
      {"RepetitionTime", r.repetitionTimeSeconds},
      {"HRF", model::hrfName(m.design.hrf)},
      {"Oversampling", m.design.oversampling},
      {"SliceTimeRef", m.design.sliceTimeRef},
      {"Drift", model::driftNames()[std::size_t(m.design.drift)]},
      {"HighPassHz", m.design.highPassHz},
      {"DriftOrder", m.design.driftOrder},
      {"NoiseModel", model::noiseModelNames()[std::size_t(m.noise)]},
      {"Threshold", model::heightThresholdText(heightThreshold(m))},
      {"ClusterExtent", o.clusters.minVoxels > 0
                            ? nlohmann::json(o.clusters.minVoxels)
                            : nlohmann::json("from the smoothness (random field theory, "
                                             "family-wise p 0.05), at least 4")},
      {"SmoothnessFwhmVoxels", r.fit.smoothnessFwhmVoxels},
      {"ClusterConnectivity", o.clusters.connectivity},
      {"Regressors", r.design.names},
      {"DegreesOfFreedom", r.fit.degreesOfFreedom()},
      {"MaskVoxels", r.fit.voxels.size()},
      {"Mask", m.maskPath.empty() ? nlohmann::json("mean of the run at least 0.2 x its 98th "
                                                   "percentile")
                                  : nlohmann::json(m.maskPath)},
      {"SmoothingFwhmMm", m.smoothFwhmMm},
      {"ArSmoothingFwhmMm", m.noise == model::NoiseModel::Ar1 ? nlohmann::json(m.arSmoothFwhmMm)
                                                              : nlohmann::json(nullptr)},
      {"Contrasts", contrasts}};
  io::writeFileAtomically(prefix + "_model.json", model.dump(2) + "\n");
  written.push_back(prefix + "_model.json");
  return written;
}

ShownVoxels shownVoxels(const GlmResult& result, const GlmContrast& contrast,
                        const model::HeightThreshold& height, const ClusterSpec& clusters) {
  const std::vector<std::uint8_t> pass =
      model::passingVoxels(height, contrast.maps.z, contrast.maps.p);
  ShownVoxels shown;
  shown.extent = clusters.minVoxels;
  if (shown.extent <= 0) {  // the default: from the data's smoothness, at the lowest z passing
    double z = std::numeric_limits<double>::infinity(), passing = 0;
    for (std::size_t k = 0; k < pass.size(); ++k)
      if (pass[k]) z = std::min(z, double(contrast.maps.z[k])), passing += 1;
    if (height.control == model::HeightControl::Z) z = height.value;
    shown.extent = std::max(kDefaultModelExtent,
                            model::clusterExtentForFwe(z, double(result.fit.voxels.size()),
                                                       result.fit.smoothnessFwhmVoxels, passing));
  }
  // Clusters of passing voxels on the run's grid, the smaller ones dropped.
  Volume passing = result.volumeOf(std::vector<float>(pass.begin(), pass.end()));
  ClusterSpec extent = clusters;
  extent.minVoxels = shown.extent;
  extent.wholeRun = false;
  removeSmallClusters(passing, 0.5, std::numeric_limits<double>::infinity(), extent);
  for (std::size_t k = 0; k < result.fit.voxels.size(); ++k)
    if (passing.voxels[std::size_t(result.fit.voxels[k])] > 0)
      shown.voxels.push_back(std::int64_t(k));
  return shown;
}

ModelPicture drawModel(std::shared_ptr<const GlmResult> result, GlmContrast contrast,
                       const ModelOptions& options, const ClusterSpec& clusters) {
  ModelPicture d;
  d.result = std::move(result);
  d.shownContrast = std::move(contrast);
  d.height = heightThreshold(options);
  const model::ContrastMaps& maps = d.contrast().maps;
  // The z volume (the opacity) does not wait for the clusters: the viewer's panel redraws here.
  parallel::TaskGroup zVolume;
  zVolume.run([&] { d.z = d.result->volumeOf(maps.z); });
  ShownVoxels shown = shownVoxels(*d.result, d.contrast(), d.height, clusters);
  d.shown = std::move(shown.voxels);
  d.extent = shown.extent;
  d.zCutoff = std::numeric_limits<double>::infinity();
  std::vector<float> shownPercent(d.result->fit.voxels.size(), 0.0f);
  for (std::int64_t k : d.shown) {
    d.zCutoff = std::min(d.zCutoff, double(maps.z[std::size_t(k)]));
    shownPercent[std::size_t(k)] = maps.percentSignalChange[std::size_t(k)];
  }
  d.map = d.result->volumeOf(shownPercent);
  d.mapCells = buildMacrocellGrid(d.map, kActivityCellVoxels);
  zVolume.wait();
  const model::DesignMatrix& design = d.result->design;
  for (std::size_t c = 0; c < design.columnCount(); ++c)
    if (design.kinds[c] != model::ColumnKind::Task &&
        design.kinds[c] != model::ColumnKind::TaskDerivative)
      d.nuisance.push_back(c);
  d.smoothing = gaussianKernel(options.smoothFwhmMm, d.result->grid);
  return d;
}

std::string ModelPicture::summary() const {
  const model::ContrastMaps& maps = contrast().maps;
  float peak = 0;
  std::vector<float> percent;
  for (std::int64_t k : shown) {
    peak = std::max(peak, maps.z[std::size_t(k)]);
    percent.push_back(maps.percentSignalChange[std::size_t(k)]);
  }
  std::nth_element(percent.begin(), percent.begin() + std::ptrdiff_t(percent.size() / 2),
                   percent.end());
  char text[256];
  std::snprintf(text, sizeof text,
                "model: contrast %s, %s, clusters of %d+ voxels: %zu of %zu voxels shown",
                contrast().expression.c_str(), model::heightThresholdText(height).c_str(), extent,
                shown.size(), result->fit.voxels.size());
  std::string line = text;
  const auto& f = result->fit.smoothnessFwhmVoxels;
  std::snprintf(text, sizeof text, ", smoothness %.1fx%.1fx%.1f voxels FWHM", f[0], f[1], f[2]);
  line += text;
  if (!shown.empty()) {
    std::snprintf(text, sizeof text, " (peak z %.2f, median %.2f %% signal change)", peak,
                  percent[percent.size() / 2]);
    line += text;
  }
  return line;
}

void ModelPicture::cleanInPlace(std::int64_t t, Volume& out) const {
  smoothVolume(out, smoothing);
  const model::GlmFit& fit = result->fit;
  const model::DesignMatrix& design = result->design;
  std::vector<float> cleaned(shown.size());
  for (std::size_t s = 0; s < shown.size(); ++s) {
    const auto k = std::size_t(shown[s]);
    const double* beta = &fit.beta[k * fit.regressors];
    double y = out.voxels[std::size_t(fit.voxels[k])];
    for (std::size_t c : nuisance) y -= design.columns[c][std::size_t(t)] * beta[c];
    cleaned[s] = float(100.0 * y / fit.mean[k]);
  }
  std::fill(out.voxels.begin(), out.voxels.end(), 0.0f);
  for (std::size_t s = 0; s < shown.size(); ++s)
    out.voxels[std::size_t(fit.voxels[std::size_t(shown[s])])] = cleaned[s];
}

std::pair<std::vector<float>, std::vector<float>> ModelPicture::course(
    std::int64_t index, const FunctionalSeries& run) const {
  const model::GlmFit& fit = result->fit;
  const auto at = std::lower_bound(fit.voxels.begin(), fit.voxels.end(), index);
  if (at == fit.voxels.end() || *at != index) return {};
  std::vector<float> raw;
  if (smoothing.empty()) {
    raw = run.timeCourse(index);
  } else {  // the smoothed run's: each time point read once, the kernel summed at the voxel
    Volume v;
    for (std::int64_t t = 0; t < run.timePoints(); ++t) {
      run.convertInto(t, v);
      raw.push_back(float(smoothedAt(smoothing, v.grid.dims, index, [&](std::int64_t i) {
        return double(v.voxels[std::size_t(i)]);
      })));
    }
  }
  const auto k = std::size_t(at - fit.voxels.begin());
  const double* beta = &fit.beta[k * fit.regressors];
  const model::DesignMatrix& design = result->design;
  std::vector<float> cleaned(raw.size()), fitted(raw.size(), 0.0f);
  for (std::size_t t = 0; t < raw.size(); ++t) {
    double nuisancePart = 0, all = 0;
    for (std::size_t c = 0; c < design.columnCount(); ++c) all += design.columns[c][t] * beta[c];
    for (std::size_t c : nuisance) nuisancePart += design.columns[c][t] * beta[c];
    cleaned[t] = float(100.0 * (raw[t] - nuisancePart) / fit.mean[k]);
    fitted[t] = float(100.0 * (all - nuisancePart) / fit.mean[k]);
  }
  return {std::move(cleaned), std::move(fitted)};
}

ModelShown modelShownOf(const LoadOptions& load) {
  return {load.model.contrasts.empty() ? "" : load.model.contrasts.front(),
          heightThreshold(load.model), load.clusters.minVoxels};
}

LoadOptions withModelShown(LoadOptions load, const ModelShown& shown) {
  ModelOptions& m = load.model;
  std::vector<std::string>& c = m.contrasts;
  if (!shown.contrast.empty()) {
    std::erase(c, shown.contrast);
    c.insert(c.begin(), shown.contrast);
  }
  m.zThreshold = m.pThreshold = m.fdrQ = m.bonferroniAlpha = std::nullopt;
  using model::HeightControl;
  const model::HeightThreshold defaults;
  switch (shown.height.control) {
    case HeightControl::Z:
      if (shown.height != defaults) m.zThreshold = shown.height.value;
      break;
    case HeightControl::P:
      m.pThreshold = shown.height.value;
      break;
    case HeightControl::Fdr:
      m.fdrQ = shown.height.value;
      break;
    case HeightControl::Bonferroni:
      m.bonferroniAlpha = shown.height.value;
      break;
  }
  load.clusters.minVoxels = shown.extent;
  return load;
}

ModelPicture redrawModel(const ModelPicture& picture, const LoadOptions& options) {
  // The fit is shared, not copied; a contrast is looked up (the fit's, the one shown) or
  // computed from it.
  const std::string& wanted = options.model.contrasts.empty()
                                  ? picture.result->contrasts.front().expression
                                  : options.model.contrasts.front();
  if (wanted == picture.contrast().expression)
    return drawModel(picture.result, picture.contrast(), options.model, options.clusters);
  for (const GlmContrast& c : picture.result->contrasts)
    if (c.expression == wanted)
      return drawModel(picture.result, c, options.model, options.clusters);
  return drawModel(picture.result,
                   makeContrast(wanted, picture.result->design, picture.result->fit), options.model,
                   options.clusters);
}

}  // namespace boldray::engine
