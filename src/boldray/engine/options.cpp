#include "boldray/engine/options.h"

namespace boldray::engine {

io::NiftiSource anatomySource(const LoadOptions& o) {
  return o.anatMemory ? io::NiftiSource(o.anatMemory) : io::NiftiSource(o.anatPath);
}

io::NiftiSource functionalSource(const LoadOptions& o) {
  return o.funcMemory ? io::NiftiSource(o.funcMemory) : io::NiftiSource(o.funcPath);
}

bool hasFunctionalInput(const LoadOptions& o) {
  return o.funcMemory || !o.funcPath.empty();
}

const NamedValues<RenderMode>& renderModeNames() {
  static const NamedValues<RenderMode> names = {{"structural", RenderMode::Structural},
                                                {"functional", RenderMode::Functional},
                                                {"combined", RenderMode::Combined}};
  return names;
}

const NamedValues<Alignment>& alignmentNames() {
  static const NamedValues<Alignment> names = {{"header", Alignment::Header},
                                               {"fit", Alignment::Fit}};
  return names;
}

const NamedValues<ActivitySign>& activitySignNames() {
  static const NamedValues<ActivitySign> names = {{"both", ActivitySign::Both},
                                                  {"positive", ActivitySign::Positive},
                                                  {"negative", ActivitySign::Negative}};
  return names;
}

const NamedValues<ThresholdMode>& thresholdModeNames() {
  static const NamedValues<ThresholdMode> names = {{"hard", ThresholdMode::Hard},
                                                   {"transparent", ThresholdMode::Transparent}};
  return names;
}

const NamedValues<Projection>& projectionNames() {
  static const NamedValues<Projection> names = {{"composite", Projection::Composite},
                                                {"mip", Projection::Maximum}};
  return names;
}

const NamedValues<LayerBlend>& layerBlendNames() {
  static const NamedValues<LayerBlend> names = {
      {"over", LayerBlend::Over}, {"add", LayerBlend::Add}, {"max", LayerBlend::Max}};
  return names;
}

const NamedValues<TimePointStorage>& storageNames() {
  static const NamedValues<TimePointStorage> names = {{"preload", TimePointStorage::Preload},
                                                      {"ondemand", TimePointStorage::OnDemand}};
  return names;
}

const NamedValues<ActivityMeasure>& measureNames() {
  static const NamedValues<ActivityMeasure> names = {{"difference", ActivityMeasure::Difference},
                                                     {"percent", ActivityMeasure::PercentChange},
                                                     {"zscore", ActivityMeasure::ZScore}};
  return names;
}

const NamedValues<TemporalSmoothing>& smoothingNames() {
  static const NamedValues<TemporalSmoothing> names = {{"none", TemporalSmoothing::None},
                                                       {"moving", TemporalSmoothing::MovingAverage},
                                                       {"gaussian", TemporalSmoothing::Gaussian}};
  return names;
}

namespace {
/// An enum's names from the model's own list of them and its parser.
template <typename Enum>
NamedValues<Enum> namedFrom(const std::vector<std::string>& names,
                            Enum (*fromName)(const std::string&)) {
  NamedValues<Enum> out;
  for (const std::string& name : names) out.emplace_back(name, fromName(name));
  return out;
}
}  // namespace

const NamedValues<model::Hrf>& hrfModelNames() {
  static const NamedValues<model::Hrf> names = namedFrom(model::hrfNames(), model::hrfFromName);
  return names;
}

const NamedValues<model::Drift>& driftModelNames() {
  static const NamedValues<model::Drift> names =
      namedFrom(model::driftNames(), model::driftFromName);
  return names;
}

const NamedValues<model::NoiseModel>& noiseModelChoiceNames() {
  static const NamedValues<model::NoiseModel> names =
      namedFrom(model::noiseModelNames(), model::noiseModelFromName);
  return names;
}

model::HeightThreshold heightThreshold(const ModelOptions& o) {
  using model::HeightControl;
  std::vector<std::pair<const char*, model::HeightThreshold>> given;
  if (o.zThreshold) given.push_back({"--z-threshold", {HeightControl::Z, *o.zThreshold}});
  if (o.pThreshold) given.push_back({"--p-threshold", {HeightControl::P, *o.pThreshold}});
  if (o.fdrQ) given.push_back({"--fdr", {HeightControl::Fdr, *o.fdrQ}});
  if (o.bonferroniAlpha)
    given.push_back({"--bonferroni", {HeightControl::Bonferroni, *o.bonferroniAlpha}});
  if (given.size() > 1)
    throw Error(std::string(given[0].first) + " and " + given[1].first +
                ": give one height threshold");
  if (given.empty()) return {};
  const model::HeightThreshold t = given[0].second;
  if (t.control != HeightControl::Z && !(t.value > 0 && t.value < 1))
    throw Error(std::string(given[0].first) + ": " + std::to_string(t.value) +
                " is not a probability in (0, 1)");
  return t;
}

}  // namespace boldray::engine
