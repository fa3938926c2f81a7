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

}  // namespace boldray::engine
