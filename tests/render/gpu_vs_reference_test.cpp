// The GPU backend must draw the reference's picture (issue "GPU ray caster"): on the golden
// scenes, synth datasets 1 and 2 in all three modes and every feature, |Δ| ≤ 0.25/255 on average
// and ≤ 2/255 in 99.9 % of the channels. In CI this runs on Mesa's llvmpipe through EGL
// (surfaceless); each comparison prints its figures ("[parity] ...").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/backends/gl/gl_renderer.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "boldray/volume/functional_series.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

gl::GlRenderer& gpu() {
  static const std::unique_ptr<gl::GlRenderer> renderer = gl::GlRenderer::makeHeadless();
  return *renderer;
}

struct Parity {
  double mean = 0, p999 = 0, worst = 0;
  int lit = 0;
};

/// |Δ| per colour channel, in 1/255, of two frames.
Parity compare(const Frame& a, const Frame& b) {
  std::vector<double> d;
  Parity p;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    d.push_back(255 * std::abs(std::clamp(a.rgba[i], 0.f, 1.f) - std::clamp(b.rgba[i], 0.f, 1.f)));
    p.lit += a.rgba[i] > 0.02;
  }
  for (double x : d) p.mean += x / double(d.size());
  std::sort(d.begin(), d.end());
  p.p999 = d[static_cast<std::size_t>(0.999 * double(d.size() - 1))];
  p.worst = d.back();
  return p;
}

void expectParity(const Scene& scene, const OrbitCamera& camera, const RenderParams& params,
                  const std::string& where, int width = 96, int height = 96) {
  cpu::ReferenceRenderer reference;
  Frame a(width, height), b(width, height);
  reference.renderScene(scene, camera, params, a);
  gpu().renderScene(scene, camera, params, b);
  const Parity p = compare(a, b);
  std::cout << "[parity] " << where << ": mean " << p.mean << "/255, 99.9% " << p.p999
            << "/255, max " << p.worst << "/255\n";
  EXPECT_LE(p.mean, 0.25) << where;
  EXPECT_LE(p.p999, 2.0) << where;
  EXPECT_GT(p.lit, 50) << where << ": the comparison needs a picture";
}

/// The load options of synth dataset `dataset`.
engine::LoadOptions synthLoad(int dataset = 1) {
  const std::string dir = test::syntheticDataset(dataset);
  engine::LoadOptions load;
  load.anatPath = dir + "/anat.nii.gz";
  load.funcPath = dir + "/func.nii.gz";
  return load;
}

constexpr RenderMode kModes[] = {RenderMode::Structural, RenderMode::Functional,
                                 RenderMode::Combined};

TEST(GpuVsReference, GoldenScenes) {
  const test::TestScene t = test::phantomScene();
  for (RenderMode mode : kModes) {
    RenderParams p;
    p.mode = mode;
    p.background = {0.05f, 0.05f, 0.1f};
    expectParity(t.scene, test::phantomCamera(t), p, "golden " + std::string(renderModeName(mode)));
  }
}

/// A synth dataset through the engine, as `render` draws it by default.
void compareDataset(int dataset, double time, const std::string& label) {
  const engine::LoadOptions load = synthLoad(dataset);
  const auto study = engine::Study::load(load);
  auto resources = study->makeScene({}, time);
  for (RenderMode mode : kModes) {
    engine::ViewOptions vo;
    vo.width = vo.height = 128;
    vo.azimuthDeg = 135;
    vo.elevationDeg = 25;
    const engine::View view = engine::makeView(vo, *study, resources->scene, mode);
    expectParity(resources->scene, view.camera, view.params,
                 label + " " + std::string(renderModeName(mode)), 128, 128);
  }
}

TEST(GpuVsReference, SynthDataset1EveryMode) {
  compareDataset(1, 35, "synth 1");
}
TEST(GpuVsReference, SynthDataset2EveryMode) {
  compareDataset(2, 40, "synth 2");
}
// A run's model (--glm): its map (dual coded: colour from the effect, opacity from z) and a
// time point of the run cleaned of the nuisance.
TEST(GpuVsReference, AModelsMapAndItsCleanedRun) {
  const engine::LoadOptions load = test::realisticModelLoad();
  const auto study = engine::Study::load(load);
  for (double time : {engine::kModelMapTime, 30.0}) {
    auto resources = study->makeScene({}, time);
    engine::ViewOptions vo;
    vo.width = vo.height = 128;
    vo.azimuthDeg = 250;  // the left hemisphere, where the sphere is
    vo.elevationDeg = 30;
    const engine::View view = engine::makeView(vo, *study, resources->scene, RenderMode::Combined);
    expectParity(resources->scene, view.camera, view.params,
                 time < 0 ? "the model's map" : "the cleaned run at 30", 128, 128);
  }
}

TEST(GpuVsReference, TemporalInterpolationBetweenTwoTimePoints) {
  compareDataset(1, 35.4, "synth 1 at time 35.4");
}

TEST(GpuVsReference, BetweenTwoResidentTimePointsTheGpuBlendsThemUploadingNothing) {
  // Precomputed activity volumes stay put, so the scene names both neighbours of a fractional
  // time: the GPU keeps them resident and blends per sample. Pictures as the reference's.
  engine::LoadOptions load = synthLoad();
  load.differenceVolumes = true;
  const auto study = engine::Study::load(load);
  auto resources = study->makeScene({}, 35);
  engine::ViewOptions vo;
  vo.width = vo.height = 96;
  vo.azimuthDeg = 135;
  vo.elevationDeg = 25;
  const engine::View view = engine::makeView(vo, *study, resources->scene, RenderMode::Combined);
  const auto renderer = gl::GlRenderer::makeHeadless();
  renderer->setScene(resources->scene, SceneChange::All);
  cpu::ReferenceRenderer reference;
  for (double t : {35.25, 35.75, 35.5}) {
    study->setTimePoint(*resources, t);
    ASSERT_GT(resources->scene.functional.blendWeight, 0);
    ASSERT_NE(resources->scene.functional.blend[1].volume, nullptr);
    renderer->setScene(resources->scene, SceneChange::TimePoint);
    Frame a(96, 96), b(96, 96);
    renderer->render(view.camera, view.params, b);
    if (t != 35.25) {
      EXPECT_EQ(renderer->lastFrameUploadBytes(), 0) << "time " << t << " uploaded again";
    }
    reference.renderScene(resources->scene, view.camera, view.params, a);
    const Parity p = compare(a, b);
    std::cout << "[parity] blended time " << t << ": mean " << p.mean << "/255, 99.9% " << p.p999
              << "/255, max " << p.worst << "/255\n";
    EXPECT_LE(p.mean, 0.25) << t;
    EXPECT_LE(p.p999, 2.0) << t;
  }
}

TEST(GpuVsReference, EveryFeatureOfTheCpuRenderers) {
  const engine::LoadOptions load = synthLoad();
  const auto study = engine::Study::load(load);
  engine::AppearanceOptions look;
  look.threshold = 0.6 * study->activityScale().threshold;  // plenty of ± activity
  auto resources = study->makeScene(look, 35);
  Scene& s = resources->scene;
  engine::ViewOptions vo;
  vo.azimuthDeg = -70;
  vo.elevationDeg = -40;
  vo.width = vo.height = 96;
  const RenderParams base = engine::makeView(vo, *study, s, RenderMode::Combined).params;
  const OrbitCamera camera = engine::makeView(vo, *study, s, RenderMode::Combined).camera;
  const Vec3 c = study->framedSphereWorld().centreWorld;
  for (RenderMode mode : kModes) {
    const std::string m(renderModeName(mode));
    RenderParams p = base;
    p.mode = mode;
    expectParity(s, camera, p, m + " ± maps (hot, cool)");
    p.stepVoxels = 2;
    expectParity(s, camera, p, m + " step 2");
    p.opacityCorrection = false;
    p.terminateAt = 1.0;
    expectParity(s, camera, p, m + " step 2, no opacity correction, no early termination");
    p = base;
    p.mode = mode;
    p.clipPlanes = {{{1, 0, 0}, c.x + 5}, {{0, -1, 0}, -c.y + 10}, {{0, 0, 1}, c.z + 20}};
    expectParity(s, camera, p, m + " 3 clip planes");
    p.cutaway = true;
    expectParity(s, camera, p, m + " cutaway");
  }
  RenderParams p = base;
  s.anatomy.shading = true;
  p.mode = RenderMode::Structural;
  expectParity(s, camera, p, "structural gradient shading");
  p.mode = RenderMode::Combined;
  expectParity(s, camera, p, "combined gradient shading");
  s.showThroughMm = 40;
  const double opacity = s.anatomy.opacityScale;
  s.anatomy.opacityScale = 0.3;
  expectParity(s, camera, p, "combined show-through, opaque shaded anatomy");
  s.showThroughMm = 0;
  s.anatomy.opacityScale = opacity;
  s.anatomy.shading = false;
  s.functional.thresholdFloor = 0.4;
  expectParity(s, camera, p, "combined transparent threshold");
  s.functional.thresholdFloor = 1;
  {  // dual coding: a z-like map of another time point, on a grid shifted by a fraction
    const Volume& current = *s.functional.current;
    const Grid& g = current.grid;
    Volume map;
    map.grid = Grid::make(g.dims, g.worldFromVoxel * Mat4::translation({0.37, 0.21, 0.13}));
    map.voxels.resize(current.voxels.size());
    for (std::size_t i = 0; i < map.voxels.size(); ++i)
      map.voxels[i] =
          float(study->activityAt(40, std::int64_t(i)) / (study->activityScale().threshold / 3.1));
    s.functional.opacityMap = &map;
    s.functional.opacityLow = 0.5;
    s.functional.opacityHigh = 3.1;
    expectParity(s, camera, p, "combined dual coding");
    s.functional.opacityMap = nullptr;
  }
  s.functional.projection = Projection::Maximum;
  expectParity(s, camera, p, "combined MIP of the activity");
  p.mode = RenderMode::Functional;
  expectParity(s, camera, p, "functional MIP of the activity");
  s.functional.projection = Projection::Composite;
  s.functional.negativeColormap = nullptr;  // the paper's one map over |activity|
  expectParity(s, camera, p, "functional one map over |activity|");
  showSigns(s.functional, true, false);
  expectParity(s, camera, p, "functional positive only");
}

TEST(GpuVsReference, OverlayMapsAndLabelsOnTheirOwnGridsInEveryModeAndBlend) {
  const auto study = engine::Study::load(synthLoad());
  auto resources = study->makeScene({}, 35);
  Scene& s = resources->scene;
  const test::OverlayFixture o(study->anatomy().grid);
  s.overlays = o.layers;
  engine::ViewOptions vo;
  vo.azimuthDeg = 60;
  vo.elevationDeg = 20;
  vo.width = vo.height = 96;
  const engine::View view = engine::makeView(vo, *study, s, RenderMode::Combined);
  {  // the layers show in this view: the GPU's picture without them would differ
    Frame with(96, 96), without(96, 96);
    gpu().renderScene(s, view.camera, view.params, with);
    Scene bare = s;
    bare.overlays.clear();
    gpu().renderScene(bare, view.camera, view.params, without);
    EXPECT_GT(compare(with, without).worst, 20.0) << "the overlays must show";
  }
  for (const LayerBlend blend : {LayerBlend::Over, LayerBlend::Add, LayerBlend::Max})
    for (RenderMode mode : kModes) {
      s.overlays[1].blend = blend;
      RenderParams p = view.params;
      p.mode = mode;
      expectParity(s, view.camera, p,
                   "overlays " + std::string(layerBlendName(blend)) + " " +
                       std::string(renderModeName(mode)));
    }
  RenderParams p = view.params;
  p.stepVoxels = 2;
  s.anatomy.shading = true;
  s.overlays[0].map.thresholdFloor = 0.5;
  expectParity(s, view.camera, p, "overlays step 2, shading, a transparent threshold");
  // Show-through looks for the map layer's activity too (the labels' is not activation): with
  // the run, and over the anatomy alone (the map lies deep in the synth brain: 80 mm).
  s.showThroughMm = 80;
  s.anatomy.opacityScale = 0.3;
  p.stepVoxels = 1;
  expectParity(s, view.camera, p, "overlays, show-through, opaque shaded anatomy");
  p.mode = RenderMode::Structural;
  expectParity(s, view.camera, p, "structural with overlays, show-through");
  {  // and it shows: the map under the opaque anatomy changes the GPU's picture
    Frame with(96, 96), without(96, 96);
    gpu().renderScene(s, view.camera, p, with);
    Scene veiled = s;
    veiled.showThroughMm = 0;
    gpu().renderScene(veiled, view.camera, p, without);
    EXPECT_GT(compare(with, without).worst, 20.0) << "show-through must show the map layer";
  }
  s.showThroughMm = 0;
  s.overlays.erase(s.overlays.begin());  // one layer fewer: the stack is made again
  expectParity(s, view.camera, p, "one overlay");
}

TEST(GpuVsReference, AnatomyAndRunOfDifferentGridsEachSampledThroughItsOwnTransform) {
  // nibabel's real pair: a big-endian anatomy and a run of another resolution and field of view.
  Warnings w;
  test::TestScene t;
  t.anatomy = loadStructuralVolume(test::nibabelDataDir() + "/anatomical.nii", w);
  FunctionalSeries run = FunctionalSeries::load(test::nibabelDataDir() + "/functional.nii",
                                                TimePointStorage::Preload, w);
  t.baseline = run.meanVolume(0, 1);
  t.current = run.volumeAt(10);
  t.link();
  const ActivityScale scale = estimateActivityScale(run, t.baseline);
  t.scene.anatomy.window = defaultWindow(t.anatomy, 0, 0);
  t.scene.functional.threshold = scale.threshold;
  t.scene.functional.maxMagnitude = scale.maxMagnitude;
  t.scene.functional.opacityScale = 0.6;
  OrbitCamera camera = OrbitCamera::fitting(t.anatomy.grid, 1.0);
  camera.azimuthDeg = 135;
  camera.elevationDeg = 25;
  camera.zoom = 1.3;
  for (RenderMode mode : kModes) {
    RenderParams p;
    p.mode = mode;
    expectParity(t.scene, camera, p, "nibabel pair " + std::string(renderModeName(mode)));
  }
}

TEST(GpuVsReference, RgbAnatomyInItsOwnColours) {
  constexpr int kN = 40;
  const std::string dir = test::scratchDir("gpu_rgb");
  io::NiftiWriteSpec spec;
  spec.dims = {kN, kN, kN};
  spec.datatype = io::DataType::Rgb24;
  spec.worldFromVoxel = test::centredGrid(kN).worldFromVoxel;
  std::vector<std::uint8_t> rgb;
  for (int k = 0; k < kN; ++k)
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        const double r = std::hypot(i - 19.5, j - 19.5, k - 19.5);
        const bool inside = r < 17;
        rgb.insert(rgb.end(), {std::uint8_t(inside ? 6 * i : 0), std::uint8_t(inside ? 6 * j : 0),
                               std::uint8_t(inside ? 255 - 6 * k : 0)});
      }
  io::writeNifti(dir + "/rgb.nii", spec, rgb);
  Warnings w;
  test::TestScene t;
  t.anatomy = loadStructuralVolume(dir + "/rgb.nii", w);
  const auto channels = loadColourChannels(dir + "/rgb.nii", t.anatomy.grid);
  t.link();
  for (int ch = 0; ch < 3; ++ch) t.scene.anatomy.colourChannels[ch] = &channels[ch];
  t.scene.anatomy.window = {10, 250};
  t.scene.anatomy.opacityScale = 0.1;
  OrbitCamera camera = OrbitCamera::fitting(t.anatomy.grid, 1.0);
  camera.azimuthDeg = 30;
  camera.elevationDeg = 20;
  RenderParams p;
  expectParity(t.scene, camera, p, "RGB anatomy");
}

TEST(GpuVsReference, TimePointsStayResidentWithinTheBudgetAndStreamBeyondIt) {
  // A time point seen once is bound again without an upload, preloaded or on demand; with no
  // budget left, each switch streams the new time point. All draw the same pictures.
  std::vector<Frame> first;
  for (TimePointStorage storage : {TimePointStorage::Preload, TimePointStorage::OnDemand})
    for (std::int64_t budget : {std::int64_t{1} << 30, std::int64_t{0}}) {
      engine::LoadOptions load = synthLoad();
      load.storage = storage;
      const auto study = engine::Study::load(load);
      auto resources = study->makeScene({}, 10);
      engine::ViewOptions vo;
      vo.width = vo.height = 48;
      const engine::View view =
          engine::makeView(vo, *study, resources->scene, RenderMode::Functional);
      const auto renderer = gl::GlRenderer::makeHeadless();
      renderer->setResidentBudgetBytes(budget);
      renderer->setScene(resources->scene, SceneChange::All);
      std::vector<Frame> pictures;
      for (double t : {10.0, 20.0, 10.0, 20.0}) {
        study->setTimePoint(*resources, t);
        renderer->setScene(resources->scene, SceneChange::TimePoint);
        Frame f(48, 48);
        renderer->render(view.camera, view.params, f);
        pictures.push_back(f);
        const std::string where = "budget " + std::to_string(budget) + ", time " +
                                  std::to_string(t) + ", frame " + std::to_string(pictures.size());
        if (budget == 0 || pictures.size() <= 2) {
          EXPECT_GT(renderer->lastFrameUploadBytes(), 0) << where;
        } else {
          EXPECT_EQ(renderer->lastFrameUploadBytes(), 0) << where << ": uploaded again";
        }
      }
      if (first.empty()) first = pictures;
      for (std::size_t i = 0; i < pictures.size(); ++i)
        EXPECT_EQ(pictures[i].rgba, first[i].rgba) << "frame " << i << " budget " << budget;
    }
  EXPECT_NE(first[0].rgba, first[1].rgba) << "two time points drew the same";
}

TEST(GpuBackend, SaysWhichContextItRendersWith) {
  const gl::GlInfo& info = gpu().info();
  EXPECT_FALSE(info.vendor.empty());
  int major = 0, minor = 0;
  ASSERT_EQ(std::sscanf(info.version.c_str(), "%d.%d", &major, &minor), 2) << info.summary();
  EXPECT_GE(major * 10 + minor, 45) << info.summary();
  std::cout << "[gpu] " << info.summary() << "\n";
}

}  // namespace
}  // namespace boldray
