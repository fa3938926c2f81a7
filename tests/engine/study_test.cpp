// The engine every front end calls: a study's load, scenes, clusters that follow the threshold,
// picking, time courses, the backend registry and stateful backends.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/engine/backends.h"
#include "boldray/engine/session.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "support/test_support.h"

namespace boldray::engine {
namespace {

/// Synth dataset 1, made once per build tree (the synthetic_datasets fixture).
std::string datasetDir() {
  return test::syntheticDataset(1);
}

LoadOptions datasetLoad() {
  LoadOptions o;
  o.anatPath = datasetDir() + "/anat.nii.gz";
  o.funcPath = datasetDir() + "/func.nii.gz";
  return o;
}

std::size_t nonZero(const Volume& v) {
  return static_cast<std::size_t>(
      std::count_if(v.voxels.begin(), v.voxels.end(), [](float x) { return x != 0; }));
}

TEST(Engine, RegistryMakesEveryNamedBackendAndRefusesOthers) {
  const std::vector<std::string> names = rendererNames();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(names.front(), "auto");  // the default comes first
  for (const std::string& name : names)
    EXPECT_EQ(makeRenderer(name)->name(), resolveRendererName(name));
  // "auto" is the GPU only where there is a hardware one; here (CI: llvmpipe) it says why not.
  const AutoRenderer& chosen = autoRenderer();
  EXPECT_TRUE(chosen.name == "gpu" || chosen.name == "fast") << chosen.name;
  EXPECT_EQ(chosen.name == "fast", !chosen.notice.empty()) << chosen.notice;
  try {
    makeRenderer("nonsense");
    FAIL() << "an unknown backend was made";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown backend 'nonsense'"), std::string::npos) << m;
    for (const std::string& name : names) EXPECT_NE(m.find(name), std::string::npos) << m;
  }
}

TEST(Engine, ClustersAreJudgedAtTheThresholdsOfTheScene) {
  LoadOptions load = datasetLoad();
  load.clusters.minVoxels = 12;
  const auto study = Study::load(load);
  AppearanceOptions high;
  high.negativeColormap = "none";
  high.threshold = 3 * study->activityScale().threshold;
  auto scene = study->makeScene(high, 0);
  ASSERT_TRUE(scene->clustered);
  EXPECT_EQ(scene->clustered->positiveThreshold, *high.threshold);

  // The viewer's slider: the thresholds move, the clusters are judged again at the new ones,
  // exactly as a fresh scene at that threshold (the CLI's --threshold) judges them.
  const double low = 0.5 * study->activityScale().threshold;
  scene->scene.functional.threshold = low;
  study->updateClusters(*scene);
  ASSERT_TRUE(scene->clustered);
  EXPECT_EQ(scene->clustered->positiveThreshold, low);
  AppearanceOptions lowOptions = high;
  lowOptions.threshold = low;
  const auto fresh = study->makeScene(lowOptions, 0);
  std::size_t kept = 0, dropped = 0;
  for (std::int64_t t = 0; t < study->timePoints(); ++t) {
    const Volume activity = *study->activityVolume(t);
    Volume expected = activity;
    removeSmallClusters(expected, low, low, load.clusters);
    EXPECT_EQ(study->activityVolume(t, scene->clustered.get())->voxels, expected.voxels) << t;
    EXPECT_EQ(study->activityVolume(t, fresh->clustered.get())->voxels, expected.voxels) << t;
    kept += nonZero(expected);
    dropped += nonZero(activity) - nonZero(expected);
  }
  EXPECT_GT(kept, 0u);
  EXPECT_GT(dropped, 0u) << "the filter must drop something at the low threshold";
  // The study's own activity is never filtered.
  study->setTimePoint(*scene, 40);
  EXPECT_EQ(scene->scene.functional.difference->voxels,
            study->activityVolume(40, scene->clustered.get())->voxels);
  EXPECT_GT(nonZero(*study->activityVolume(40)), nonZero(*scene->scene.functional.difference));
}

TEST(Engine, OnDemandClustersDrawWhatPreloadedOnesDraw) {
  // Preloaded, the clustered activity's cells are made for every time point at once; on
  // demand, for the time point shown, and made again when the clusters change with the
  // threshold (stale cells would skip activity the new threshold shows).
  LoadOptions load = datasetLoad();
  load.clusters.minVoxels = 12;
  const auto preloaded = Study::load(load);
  load.storage = TimePointStorage::OnDemand;
  const auto onDemand = Study::load(load);
  AppearanceOptions high;
  high.threshold = 2 * preloaded->activityScale().threshold;
  auto a = preloaded->makeScene(high, 40), b = onDemand->makeScene(high, 40);
  ASSERT_TRUE(a->clustered && b->clustered);
  EXPECT_FALSE(a->clustered->cells.empty());
  EXPECT_TRUE(b->clustered->cells.empty()) << "on demand: no pass over the whole run";
  ViewOptions vo;
  vo.width = vo.height = 64;
  const View view = makeView(vo, *preloaded, a->scene, RenderMode::Combined);
  const auto draw = [&](const Scene& scene) {
    cpu::FastRenderer r;
    Frame frame(64, 64);
    r.renderScene(scene, view.camera, view.params, frame);
    return frame.rgba;
  };
  EXPECT_EQ(draw(a->scene), draw(b->scene));
  for (SceneResources* r : {a.get(), b.get()}) {
    r->scene.functional.threshold = 0.6 * preloaded->activityScale().threshold;
    r->scene.functional.negativeThreshold = r->scene.functional.threshold;
  }
  preloaded->updateClusters(*a);
  onDemand->updateClusters(*b);
  for (double t : {40.0, 41.0}) {
    preloaded->setTimePoint(*a, t);
    onDemand->setTimePoint(*b, t);
    EXPECT_EQ(draw(a->scene), draw(b->scene)) << "at the lower threshold, time " << t;
    // Both skip by the ranges of the activity they show.
    const MacrocellGrid shown =
        buildMacrocellGrid(*b->scene.functional.difference, kActivityCellVoxels);
    for (const SceneResources* r : {a.get(), b.get()}) {
      EXPECT_EQ(r->scene.functional.activityCells->lowUnits, shown.lowUnits) << t;
      EXPECT_EQ(r->scene.functional.activityCells->highUnits, shown.highUnits) << t;
    }
  }
}

TEST(Engine, PickingHonoursTheModeAndTheClipPlanes) {
  const auto study = Study::load(datasetLoad());
  auto resources = study->makeScene({}, 0);
  ViewOptions vo;
  vo.width = vo.height = 64;
  const View view = makeView(vo, *study, resources->scene, RenderMode::Structural);
  const CameraFrame frame = cameraFrame(view.camera, 64, 64);
  const Ray ray = frame.rayThroughPixel(32, 32);  // from anterior through the brain's centre
  const auto front = study->pick(resources->scene, view.params, ray, 0);
  ASSERT_TRUE(front);
  // A clip plane through the centre, removing the anterior half: the surface moves back.
  RenderParams clipped = view.params;
  const Vec3 centre = study->anatomy().grid.centreWorld();
  clipped.clipPlanes = {{{0, 1, 0}, centre.y}};
  const auto behind = study->pick(resources->scene, clipped, ray, 0);
  ASSERT_TRUE(behind);
  EXPECT_LT(behind->y, centre.y + 1.0);
  EXPECT_GT(front->y, behind->y + 20) << "the anterior surface is in front of the cut";
  // In functional mode only the activity shows: a ray that misses it picks nothing.
  RenderParams functional = view.params;
  functional.mode = RenderMode::Functional;
  const Ray corner = frame.rayThroughPixel(1, 1);
  EXPECT_FALSE(study->pick(resources->scene, functional, corner, 40));
  EXPECT_TRUE(study->pick(resources->scene, view.params, ray, 40));
}

TEST(Engine, TimeCourseIsTheActivityOfTheNearestFunctionalVoxel) {
  const auto study = Study::load(datasetLoad());
  const Grid& g = study->data().functional->grid();
  const Vec3 posWorld = g.worldFromVoxel.transformPoint({20.2, 30.4, 11.8});
  const TimeCourse c = study->timeCourse(posWorld);
  ASSERT_EQ(c.functionalIndex, 20 + 64 * (30 + 64 * 12));
  ASSERT_EQ(static_cast<std::int64_t>(c.values.size()), study->timePoints());
  EXPECT_FALSE(c.isActivity);  // the paper's difference: the signal around its baseline
  for (std::int64_t t = 0; t < study->timePoints(); ++t)
    EXPECT_NEAR(c.values[static_cast<std::size_t>(t)] - c.baseline,
                study->activityAt(t, c.functionalIndex), 1e-3);
  EXPECT_EQ(study->timeCourse({1e4, 0, 0}).functionalIndex, -1);  // outside the run
}

TEST(Engine, ARunTooLargeToPreloadIsHeldOnDemandWithOneWarning) {
  // Dataset 1's run is 24.8 MB of voxels, its anatomy 16.8 MB: a 20 MB cap takes the anatomy,
  // and holds the run on demand (indexed in its file) instead of refusing it.
  LoadOptions load = datasetLoad();
  load.maxMemoryGiB = 20.0 / 1024;
  const auto capped = Study::load(load);
  EXPECT_EQ(capped->data().functional->storage(), TimePointStorage::OnDemand);
  const auto& w = capped->warnings();
  EXPECT_EQ(std::count_if(w.begin(), w.end(),
                          [](const std::string& s) {
                            return s.find("held on demand") != std::string::npos &&
                                   s.find("func.nii.gz") != std::string::npos;
                          }),
            1);
  EXPECT_LT(capped->data().functional->heldBytes(), 4 << 20) << "the index, not the run";
  const auto preloaded = Study::load(datasetLoad());
  auto a = capped->makeScene({}, 40), b = preloaded->makeScene({}, 40);
  EXPECT_EQ(a->scene.functional.current->voxels, b->scene.functional.current->voxels);
  EXPECT_EQ(capped->activityScale().threshold, preloaded->activityScale().threshold);
}

/// The q-quantile of all of `v` (linear between order statistics), sorted in full.
double exactQuantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const double f = pos - double(lo);
  return v[lo] * (1 - f) + v[std::min(lo + 1, v.size() - 1)] * f;
}

TEST(Engine, DefaultsFromBoundedSamplesAreCloseToTheExactValues) {
  // The defaults come from bounded samples with exact selection on them: the anatomy's window
  // from at most 2 M evenly strided voxels, the activity's noise σ (and so the threshold) from 16
  // evenly spread time points. Against the same statistics over every voxel and every time
  // point: the window within 1 % of its width, the threshold within 5 %.
  const auto study = Study::load(datasetLoad());
  const StudyData& d = study->data();
  std::vector<double> anatomy;
  const auto& g = d.anatomy.grid.dims;
  for (std::int64_t k = 0; k < g[2]; ++k)
    for (std::int64_t j = 0; j < g[1]; ++j)
      for (std::int64_t i = 0; i < g[0]; ++i)
        if (const float v = d.anatomy.at(i, j, k); v != 0) anatomy.push_back(v);
  const double low = exactQuantile(anatomy, kWindowLowFraction);
  const double high = exactQuantile(anatomy, kWindowHighFraction);
  EXPECT_NEAR(d.anatomyWindow.min, low, 0.01 * (high - low));
  EXPECT_NEAR(d.anatomyWindow.max, high, 0.01 * (high - low));

  std::vector<double> baseline(d.baseline.voxels.begin(), d.baseline.voxels.end());
  std::erase(baseline, 0.0);
  const double maskLevel = 0.2 * exactQuantile(baseline, 0.98);
  std::vector<double> magnitudes;
  for (std::int64_t t = 1; t < study->timePoints(); ++t)
    for (std::size_t i = 0; i < d.baseline.voxels.size(); ++i)
      if (d.baseline.voxels[i] > maskLevel)
        magnitudes.push_back(std::abs(study->activityAt(t, std::int64_t(i))));
  const double exactThreshold = kThresholdSigmas * exactQuantile(magnitudes, 0.5) / 0.6745;
  EXPECT_NEAR(study->activityScale().threshold, exactThreshold, 0.05 * exactThreshold);
  std::cout << "[defaults] window " << d.anatomyWindow.min << ".." << d.anatomyWindow.max
            << " (exact " << low << ".." << high << "), threshold "
            << study->activityScale().threshold << " (exact " << exactThreshold << ")\n";
}

TEST(Engine, ALoadCanBeCancelled) {
  int stages = 0;
  const std::function<bool()> cancelled = [&] { return stages >= 2; };
  LoadControl control;
  control.onProgress = [&](double, const char*) { ++stages; };
  control.cancelled = &cancelled;
  EXPECT_THROW(Study::load(datasetLoad(), control), Cancelled);
  EXPECT_EQ(stages, 2);
}

TEST(Engine, TheDefaultViewFillsTheImageWithTheBrainNotItsGrid) {
  // Synth anatomy: ch2bet's brain in a 256×256×128 grid with much air around it. Framing the
  // grid left the brain at ~40 % of the width; framing the visible voxels fills the view.
  const auto study = Study::load(datasetLoad());
  const auto resources = study->makeScene({}, 0);
  const Grid& g = study->anatomy().grid;
  EXPECT_LT(study->framedSphereWorld().radiusMm,
            0.8 * length(g.cornersWorld()[0] - g.centreWorld()));
  for (double azimuth : {0.0, 90.0, 135.0}) {
    ViewOptions vo;
    vo.width = vo.height = 128;
    vo.azimuthDeg = azimuth;
    vo.elevationDeg = azimuth == 135 ? 25 : 0;
    const View view = makeView(vo, *study, resources->scene, RenderMode::Structural);
    Frame f(128, 128);
    makeRenderer("fast")->renderScene(resources->scene, view.camera, view.params, f);
    int first = 128, last = -1, top = 128, bottom = -1;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x)
        if (f.pixel(x, y)[3] > 0.1f)
          first = std::min(first, x), last = std::max(last, x), top = std::min(top, y),
          bottom = std::max(bottom, y);
    const double wide = (last - first + 1) / 128.0, high = (bottom - top + 1) / 128.0;
    EXPECT_GT(std::max(wide, high), 0.55) << "azimuth " << azimuth;  // the grid gave ~0.37
    EXPECT_GT(first, 0) << "nothing cut at the left, azimuth " << azimuth;
    EXPECT_LT(last, 127) << "nothing cut at the right, azimuth " << azimuth;
    EXPECT_GT(top, 0) << "nothing cut at the top, azimuth " << azimuth;
    EXPECT_LT(bottom, 127) << "nothing cut at the bottom, azimuth " << azimuth;
  }
}

TEST(Engine, IncrementalPlaybackDrawsEveryFrameAsAFullRenderDoes) {
  // The fast renderer told only a new time point casts only the tiles activity can reach; every
  // frame of the run must equal a full render, bit for bit, in both modes that show activity.
  for (TimePointStorage storage : {TimePointStorage::Preload, TimePointStorage::OnDemand}) {
    LoadOptions load = datasetLoad();
    load.storage = storage;
    const auto study = Study::load(load);
    auto resources = study->makeScene({}, 0);
    for (RenderMode mode : {RenderMode::Combined, RenderMode::Functional}) {
      ViewOptions vo;
      vo.width = vo.height = 96;
      vo.azimuthDeg = 135;
      vo.elevationDeg = 25;
      const View view = makeView(vo, *study, resources->scene, mode);
      cpu::FastRenderer incremental, full;
      full.setIncrementalPlayback(false);
      // The full render casts every tile a visible cell projects to (the others are the
      // background); the incremental one, of those, only the tiles activity reaches.
      std::int64_t skipped = 0;
      Frame a(96, 96), b(96, 96);
      for (double t = 0; t < double(study->timePoints()); t += t < 60 ? 1.0 : 2.5) {
        study->setTimePoint(*resources, t);
        const SceneChange change = t == 0 ? SceneChange::All : SceneChange::TimePoint;
        incremental.setScene(resources->scene, change);
        full.setScene(resources->scene, change);
        // Whatever the caller's frame holds, every pixel must come from the renderer.
        std::fill(a.rgba.begin(), a.rgba.end(), -1.0f);
        incremental.render(view.camera, view.params, a);
        full.render(view.camera, view.params, b);
        ASSERT_EQ(a.rgba, b.rgba) << renderModeName(mode) << " at time " << t;
        if (t > 0) skipped += full.lastFrameTilesCast() - incremental.lastFrameTilesCast();
      }
      EXPECT_GT(skipped, 0) << "playback cast every tile: nothing incremental";
      // A new camera or a new threshold is drawn whole.
      OrbitCamera turned = view.camera;
      turned.azimuthDeg += 10;
      incremental.render(turned, view.params, a);
      full.render(turned, view.params, b);
      EXPECT_EQ(incremental.lastFrameTilesCast(), full.lastFrameTilesCast());
      resources->scene.functional.threshold *= 0.8;
      incremental.setScene(resources->scene, SceneChange::Appearance);
      full.setScene(resources->scene, SceneChange::Appearance);
      incremental.render(turned, view.params, a);
      full.render(turned, view.params, b);
      EXPECT_EQ(incremental.lastFrameTilesCast(), full.lastFrameTilesCast());
      EXPECT_EQ(a.rgba, b.rgba);
      resources->scene.functional.threshold /= 0.8;
    }
  }
}

TEST(Engine, AStatefulBackendToldOnlyTheTimePointDrawsWhatAFreshOneDraws) {
  const auto study = Study::load(datasetLoad());
  auto resources = study->makeScene({}, 0);
  ViewOptions vo;
  vo.width = vo.height = 48;
  vo.azimuthDeg = 135;
  vo.elevationDeg = 25;
  const View view = makeView(vo, *study, resources->scene, RenderMode::Combined);
  for (const std::string& name : rendererNames()) {
    if (name == "auto") continue;  // one of the others
    const auto playing = makeRenderer(name);
    playing->setScene(resources->scene, SceneChange::All);
    Frame a(48, 48), b(48, 48);
    playing->render(view.camera, view.params, a);
    for (double t : {10.0, 40.0, 40.5, 41.0, 3.0}) {
      study->setTimePoint(*resources, t);
      playing->setScene(resources->scene, SceneChange::TimePoint);
      playing->render(view.camera, view.params, a);
      makeRenderer(name)->renderScene(resources->scene, view.camera, view.params, b);
      EXPECT_EQ(a.rgba, b.rgba) << name << " at time " << t;
    }
    // A new window is an appearance change: told, the backend draws it.
    resources->scene.anatomy.window.max *= 0.5;
    playing->setScene(resources->scene, SceneChange::Appearance);
    playing->render(view.camera, view.params, a);
    makeRenderer(name)->renderScene(resources->scene, view.camera, view.params, b);
    EXPECT_EQ(a.rgba, b.rgba) << name << " after a window change";
    resources->scene.anatomy.window.max *= 2;
  }
}

}  // namespace
}  // namespace boldray::engine

namespace boldray::engine {
namespace {

TEST(Study, ATimePointOfAnAnatomyAloneIsAClearErrorNotACrash) {
  LoadOptions o;
  o.anatPath = datasetDir() + "/anat.nii.gz";
  const auto study = Study::load(o);
  auto resources = study->makeScene({}, 0);
  try {
    study->setTimePoint(*resources, 0);
    ADD_FAILURE() << "set a time point without a run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no run"), std::string::npos) << e.what();
  }
  RenderSession session(*study);  // the session never asks for one
  EXPECT_NO_THROW(session.set({}, {}, std::nullopt, 3.0));
  EXPECT_EQ(session.mode(), RenderMode::Structural);
}

TEST(RenderSession, WorksOutWhatChangedFromTheOptionsAlone) {
  const auto study = Study::load(datasetLoad());
  RenderSession session(*study);
  AppearanceOptions look;
  ViewOptions view;
  view.width = view.height = 32;
  view.renderer = "fast";
  EXPECT_EQ(session.set(look, view, std::nullopt, 10.0), SceneChange::All);
  EXPECT_EQ(session.set(look, view, std::nullopt, 10.0), SceneChange::None);
  view.azimuthDeg = 40;  // the camera: nothing for the backend to be told
  EXPECT_EQ(session.set(look, view, RenderMode::Functional, 10.0), SceneChange::None);
  EXPECT_EQ(session.set(look, view, RenderMode::Functional, 11.5), SceneChange::TimePoint);
  look.threshold = 50;  // a new scene, pointed at the time shown
  EXPECT_EQ(session.set(look, view, RenderMode::Functional, 11.5),
            SceneChange::Appearance | SceneChange::TimePoint);
  view.renderer = "reference";
  EXPECT_EQ(session.set(look, view, RenderMode::Functional, 11.5), SceneChange::All);
  try {
    session.set(look, view, std::nullopt, double(study->timePoints()));
    ADD_FAILURE() << "took a time past the run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--time"), std::string::npos) << e.what();
  }
  // A call that fails halfway leaves nothing untold: the backend draws what a fresh session
  // draws.
  look.threshold = 70;
  EXPECT_THROW(session.set(look, view, RenderMode::Functional, -1.0), Error);
  const SceneChange after = session.set(look, view, RenderMode::Functional, 11.5);
  EXPECT_TRUE(any(after, SceneChange::Appearance)) << int(after);
  Frame drawn, fresh;
  session.render(drawn);
  RenderSession other(*study);
  other.set(look, view, RenderMode::Functional, 11.5);
  other.render(fresh);
  EXPECT_EQ(drawn.rgba, fresh.rgba);
  // Without a time: the most active time point, as `boldray render` shows.
  session.set({}, view);
  auto resources = study->makeScene({}, 0);
  EXPECT_EQ(session.time(), double(study->mostActiveTimePoint(resources->scene.functional.threshold,
                                                              resources->clustered.get())));
}

/// Pearson's correlation of two series of one length.
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = double(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

/// A realistic run's model (tSNR 70, 1.5 % in a 7 mm sphere): drawn as its map by default, and
/// over time as the run cleaned of the nuisance, the same on both storages.
TEST(Engine, AModelIsDrawnAsItsMapAndOverTimeAsTheCleanedRun) {
  std::vector<std::unique_ptr<Study>> studies;
  for (TimePointStorage storage : {TimePointStorage::Preload, TimePointStorage::OnDemand}) {
    LoadOptions load = test::realisticModelLoad();
    load.storage = storage;
    studies.push_back(Study::load(load));
  }
  const Study& study = *studies[0];
  const ModelPicture* model = study.model();
  ASSERT_NE(model, nullptr);
  ASSERT_GE(model->shown.size(), 25u) << model->summary();
  const Grid& grid = model->result->grid;
  const model::GlmFit& fit = model->result->fit;
  for (std::int64_t k : model->shown) {  // within a voxel of the sphere
    const std::int64_t i = fit.voxels[std::size_t(k)];
    const Vec3 voxel{double(i % grid.dims[0]), double(i / grid.dims[0] % grid.dims[1]),
                     double(i / grid.dims[0] / grid.dims[1])};
    const Vec3 world = grid.worldFromVoxel.transformPoint(voxel);
    const Vec3 blob{kRealisticBlobWorld[0], kRealisticBlobWorld[1], kRealisticBlobWorld[2]};
    EXPECT_LE(length(world - blob), kRealisticBlobRadiusMm + 3.5) << i;
    EXPECT_NEAR(model->map.voxels[std::size_t(i)],
                model->contrast().maps.percentSignalChange[std::size_t(k)], 1e-6);
  }
  EXPECT_EQ(nonZero(model->map), model->shown.size());
  // Both storages: the same fit and the same cleaned time points.
  const ModelPicture& other = *studies[1]->model();
  EXPECT_EQ(other.shown, model->shown);
  EXPECT_EQ(other.map.voxels, model->map.voxels);
  for (std::int64_t t : {0, 17, 159})
    EXPECT_EQ(studies[1]->activityVolume(t)->voxels, study.activityVolume(t)->voxels) << t;
  // Over time the shown voxels' mean follows the task regressor (the blocks switch on and off),
  // and one voxel's time course is the cleaned run with the model's fit.
  const std::vector<double>& task = model->result->design.columns[0];
  std::vector<double> mean;
  for (std::int64_t t = 0; t < study.timePoints(); ++t) {
    const auto a = study.activityVolume(t);
    double sum = 0;
    for (std::int64_t k : model->shown) sum += a->voxels[std::size_t(fit.voxels[std::size_t(k)])];
    mean.push_back(sum / double(model->shown.size()));
  }
  EXPECT_GT(correlation(mean, task), 0.9);
  const std::int64_t peak = fit.voxels[std::size_t(model->shown.front())];
  const TimeCourse course = study.timeCourse(grid.worldFromVoxel.transformPoint(
      {double(peak % grid.dims[0]), double(peak / grid.dims[0] % grid.dims[1]),
       double(peak / grid.dims[0] / grid.dims[1])}));
  ASSERT_EQ(course.values.size(), 160u);
  ASSERT_EQ(course.fitted.size(), 160u);
  for (std::int64_t t : {0, 40, 100})
    EXPECT_NEAR(course.values[std::size_t(t)], study.activityVolume(t)->voxels[std::size_t(peak)],
                1e-4);
  EXPECT_GT(correlation(std::vector<double>(course.fitted.begin(), course.fitted.end()), task),
            0.999);
  // A session shows the map unless a time point is asked for.
  RenderSession session(*studies[0]);
  ViewOptions view;
  view.width = view.height = 64;
  view.renderer = "fast";
  session.set(AppearanceOptions{}, view);
  EXPECT_EQ(session.time(), kModelMapTime);
  EXPECT_EQ(session.resources().scene.functional.difference, &model->map);
  EXPECT_EQ(session.resources().scene.functional.opacityMap, &model->z);
  session.set(AppearanceOptions{}, view, std::nullopt, 16.0);
  EXPECT_EQ(session.time(), 16.0);
  // The fast renderer draws the map as the reference does (the GPU's: GpuVsReference).
  Frame fast, reference;
  view.azimuthDeg = 250;  // the left hemisphere, where the sphere is
  session.set(AppearanceOptions{}, view);
  session.render(fast);
  view.renderer = "reference";
  session.set(AppearanceOptions{}, view);
  session.render(reference);
  double worst = 0;
  int warm = 0;
  for (std::size_t i = 0; i < fast.rgba.size(); i += 4) {
    for (std::size_t c = 0; c < 3; ++c)
      worst = std::max(worst, 255.0 * std::abs(double(fast.rgba[i + c] - reference.rgba[i + c])));
    warm += reference.rgba[i] > reference.rgba[i + 2] + 0.15f;
  }
  EXPECT_LE(worst, 2.0);
  EXPECT_GT(warm, 5) << "the map shows";
}

// The viewer's model panel: another threshold, extent or contrast of the fit, shown without
// fitting again, is the picture a study loaded with those options draws.
TEST(Engine, AModelShownAnotherWayDrawsWhatAFreshFitDraws) {
  const LoadOptions load = test::realisticModelLoad();
  auto study = std::shared_ptr<Study>(Study::load(load));
  RenderSession session(study);
  ViewOptions view;
  view.width = view.height = 96;
  view.renderer = "fast";
  AppearanceOptions appearance;
  appearance.maxActivity = 2;  // one colour scale for every picture compared
  session.set(appearance, view);
  const std::size_t before = study->model()->shown.size();
  EXPECT_FALSE(session.showModel(modelShownOf(load)));  // what shows already
  const ModelShown shown{"2*motor", {model::HeightControl::Z, 4.5}, 5};
  ASSERT_TRUE(session.showModel(shown));
  session.set(appearance, view);
  Frame redrawn;
  session.render(redrawn);
  EXPECT_LT(study->model()->shown.size(), before);
  EXPECT_GT(study->model()->shown.size(), 0u);
  EXPECT_EQ(study->model()->contrast().expression, "2*motor");
  EXPECT_EQ(session.resources().scene.functional.difference, &study->model()->map);

  const LoadOptions asked = withModelShown(load, shown);
  EXPECT_EQ(asked.model.contrasts, std::vector<std::string>{"2*motor"});
  EXPECT_EQ(asked.model.zThreshold, 4.5);
  EXPECT_EQ(asked.clusters.minVoxels, 5);
  EXPECT_EQ(modelShownOf(asked), shown);
  auto fresh = std::shared_ptr<Study>(Study::load(asked));
  EXPECT_EQ(fresh->model()->shown, study->model()->shown);
  RenderSession freshSession(fresh);
  freshSession.set(appearance, view);
  Frame drawn;
  freshSession.render(drawn);
  EXPECT_EQ(drawn.rgba, redrawn.rgba);

  // An FDR threshold and back to the first contrast; an unknown regressor changes nothing.
  EXPECT_TRUE(session.showModel({"motor", {model::HeightControl::Fdr, 0.05}, 0}));
  EXPECT_EQ(study->model()->contrast().expression, "motor");
  const ModelShown fdr = modelShownOf(study->options());
  EXPECT_THROW(session.showModel({"grip", {}, 0}), Error);
  EXPECT_EQ(modelShownOf(study->options()), fdr);
}

}  // namespace
}  // namespace boldray::engine
