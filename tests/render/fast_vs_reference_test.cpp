// The fast renderer must draw the reference's picture: every mode, steps 1 and 2, several views,
// big- and little-endian real inputs. Limits (issue "Fast CPU ray caster"): max |Δ| ≤ 2/255 per
// channel, mean |Δ| ≤ 0.25/255.

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/backends/cpu/fast_renderer.h"
#include "boldray/backends/cpu/reference_renderer.h"
#include "boldray/volume/bricked_volume.h"
#include "boldray/volume/functional_series.h"
#include "render/render_fixtures.h"

namespace boldray {
namespace {

struct Pair {
  Volume anatomy, baseline, difference;
  std::unique_ptr<FunctionalSeries> run;
  ActivityScale activity;
};

Pair loadPair(const std::string& anatPath, const std::string& funcPath) {
  Pair p;
  Warnings w;
  p.anatomy = loadStructuralVolume(anatPath, w);
  p.run = std::make_unique<FunctionalSeries>(
      FunctionalSeries::load(funcPath, TimePointStorage::Preload, w));
  p.baseline = p.run->meanVolume(0, 1);
  p.activity = estimateActivityScale(*p.run, p.baseline);
  return p;
}

/// Points the activity layer at time point `time` of the pair, with the data's default scale.
void showActivity(FunctionalLayer& f, Pair& p, std::int64_t time) {
  f.current = &p.run->volumeAt(time);
  f.baseline = &p.baseline;
  f.threshold = p.activity.threshold;
  f.maxMagnitude = p.activity.maxMagnitude;
}

/// A camera framing `grid`, turned to `azimuthDeg` and `elevationDeg`.
OrbitCamera turnedCamera(const Grid& grid, double azimuthDeg, double elevationDeg = 0) {
  OrbitCamera cam = OrbitCamera::fitting(grid, 1.0);
  cam.azimuthDeg = azimuthDeg;
  cam.elevationDeg = elevationDeg;
  return cam;
}

RenderParams paramsFor(RenderMode mode) {
  RenderParams params;
  params.mode = mode;
  return params;
}

/// The limits: max |Δ| ≤ 2/255 per channel, mean |Δ| ≤ 0.25/255, on a picture.
void expectSamePicture(Renderer& reference, Renderer& fast, const Scene& s, const OrbitCamera& cam,
                       const RenderParams& p, const std::string& where, int width = 96,
                       int height = 96) {
  Frame a(width, height), b(width, height);
  reference.renderScene(s, cam, p, a);
  fast.renderScene(s, cam, p, b);
  double worst = 0, sum = 0, lit = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = std::abs(std::clamp(a.rgba[i], 0.f, 1.f) - std::clamp(b.rgba[i], 0.f, 1.f));
    worst = std::max(worst, d);
    sum += d;
    lit += a.rgba[i] > 0.02;
  }
  const double mean = sum / (a.rgba.size() * 0.75);
  EXPECT_LE(worst * 255, 2.0) << where;
  EXPECT_LE(mean * 255, 0.25) << where;
  EXPECT_GT(lit, 50) << where << ": the comparison needs a picture";
}

void compareAll(Pair& pair, std::int64_t time, const std::string& label) {
  test::TestScene t;
  t.link();
  Scene& s = t.scene;
  s.anatomy.volume = &pair.anatomy;
  s.anatomy.window = defaultWindow(pair.anatomy, 0, 0);
  s.anatomy.opacityScale = 0.08;
  s.functional.current = &pair.run->volumeAt(time);
  s.functional.baseline = &pair.baseline;
  s.functional.threshold = pair.activity.threshold;
  s.functional.maxMagnitude = pair.activity.maxMagnitude;
  s.functional.opacityScale = 0.6;
  // Precomputed difference, for the option's own comparison.
  pair.difference = *s.functional.current;
  for (std::size_t i = 0; i < pair.difference.voxels.size(); ++i)
    pair.difference.voxels[i] -= pair.baseline.voxels[i];

  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast, perSample;  // activity from a per-frame difference, or per sample
  perSample.setActivityPerSample(true);
  const double views[3][2] = {{0, 0}, {135, 25}, {-70, -40}};
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined})
    for (double step : {1.0, 2.0})
      for (const auto& view : views)
        for (bool useDifference : {false, true}) {
          if (useDifference && mode == RenderMode::Structural) continue;
          s.functional.difference = useDifference ? &pair.difference : nullptr;
          OrbitCamera cam = OrbitCamera::fitting(pair.anatomy.grid, 1.0);
          cam.azimuthDeg = view[0];
          cam.elevationDeg = view[1];
          cam.zoom = 1.3;
          RenderParams p;
          p.mode = mode;
          p.stepVoxels = step;
          const std::string where = label + " " + std::string(renderModeName(mode)) + " step " +
                                    std::to_string(step) + " azimuth " + std::to_string(view[0]) +
                                    (useDifference ? " difference volume" : "");
          expectSamePicture(reference, fast, s, cam, p, where);
          if (!useDifference && mode != RenderMode::Structural)
            expectSamePicture(reference, perSample, s, cam, p, where + " per sample");
        }
}

TEST(FastVsReference, NibabelPairBigEndianAnatomy) {
  Pair p = loadPair(test::nibabelDataDir() + "/anatomical.nii",
                    test::nibabelDataDir() + "/functional.nii");
  compareAll(p, 10, "nibabel");
}

TEST(FastVsReference, SynthDatasetLittleEndian) {
  const std::string dir = test::syntheticDataset(1);
  Pair p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  compareAll(p, 35, "synth");
}

TEST(FastVsReference, PlusMinusClipPlanesCutawayMipAndShading) {
  const std::string dir = test::syntheticDataset(1);
  Pair p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  test::TestScene t;
  t.link();
  Scene& s = t.scene;
  Colormap hot = loadColormap("hot"), cool = loadColormap("cool");
  s.anatomy.volume = &p.anatomy;
  s.anatomy.window = defaultWindow(p.anatomy, 0, 0);
  s.anatomy.opacityScale = 0.08;
  s.functional.current = &p.run->volumeAt(35);
  s.functional.baseline = &p.baseline;
  s.functional.colormap = &hot;
  s.functional.negativeColormap = &cool;
  s.functional.threshold = p.activity.threshold;
  s.functional.negativeThreshold = 0.8 * p.activity.threshold;
  s.functional.maxMagnitude = p.activity.maxMagnitude;
  s.functional.opacityScale = 0.6;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  OrbitCamera cam = OrbitCamera::fitting(p.anatomy.grid, 1.0);
  cam.azimuthDeg = 135;
  cam.elevationDeg = 25;
  cam.zoom = 1.3;
  const Vec3 centre = p.anatomy.grid.centreWorld();
  const ClipPlane sagittal{{1, 0, 0}, centre.x + 5};
  const ClipPlane axial{normalize({0.2, 0.1, 1}), dot(normalize({0.2, 0.1, 1}), centre)};
  for (RenderMode mode : {RenderMode::Functional, RenderMode::Combined, RenderMode::Structural})
    for (int variant = 0; variant < 7; ++variant) {
      if (mode == RenderMode::Structural && variant != 4) continue;
      RenderParams params;
      params.mode = mode;
      s.functional.projection = variant == 3 ? Projection::Maximum : Projection::Composite;
      s.anatomy.shading = variant == 4;
      // Transparent thresholds, ± and one map over |activity| (its one threshold for both).
      s.functional.thresholdFloor = variant >= 5 ? 0.4 : 1;
      s.functional.negativeColormap = variant == 6 ? nullptr : &cool;
      if (variant == 1) params.clipPlanes = {sagittal};
      if (variant == 2) params.clipPlanes = {sagittal, axial}, params.cutaway = true;
      if (variant == 3) params.clipPlanes = {axial};
      const char* names[] = {"plus/minus",
                             "clip plane",
                             "cutaway",
                             "MIP with a clip plane",
                             "gradient shading",
                             "transparent threshold, plus/minus",
                             "transparent threshold, one map"};
      expectSamePicture(reference, fast, s, cam, params,
                        std::string(renderModeName(mode)) + " " + names[variant]);
    }
}

/// A z-like map of time point `time`'s activity (activity / (threshold / 3.1)) on a grid of
/// its own: the run's, shifted by a fraction of a voxel and with a coarser y spacing, so that
/// it is sampled through its own transform.
Volume opacityMapOf(Pair& p, std::int64_t time) {
  const Volume& current = p.run->volumeAt(time);
  const Grid& g = current.grid;
  const Grid mapGrid = Grid::make(
      g.dims, g.worldFromVoxel * Mat4::translation({0.37, 0.21, 0.13}) * Mat4::scale({1, 1.1, 1}));
  Volume map = test::makeVolume(mapGrid, [](double, double, double) { return 0.0; });
  for (std::size_t i = 0; i < map.voxels.size(); ++i)
    map.voxels[i] = static_cast<float>((current.voxels[i] - p.baseline.voxels[i]) /
                                       (p.activity.threshold / 3.1));
  return map;
}

TEST(FastVsReference, DualCodingTakesOpacityFromASecondMapOnItsOwnGrid) {
  const std::string dir = test::syntheticDataset(1);
  Pair p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  const Volume map = opacityMapOf(p, 40);  // a map of another time point: opacity ≠ colour
  test::TestScene t;
  t.link();
  Scene& s = t.scene;
  Colormap hot = loadColormap("hot"), cool = loadColormap("cool");
  s.anatomy.volume = &p.anatomy;
  s.anatomy.window = defaultWindow(p.anatomy, 0, 0);
  s.anatomy.opacityScale = 0.08;
  showActivity(s.functional, p, 35);
  s.functional.colormap = &hot;
  s.functional.negativeColormap = &cool;
  s.functional.negativeThreshold = p.activity.threshold;
  s.functional.opacityScale = 0.6;
  s.functional.opacityMap = &map;
  s.functional.opacityLow = 0.5;
  s.functional.opacityHigh = 3.1;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  const OrbitCamera cam = turnedCamera(p.anatomy.grid, 135, 25);
  for (RenderMode mode : {RenderMode::Functional, RenderMode::Combined}) {
    const std::string m(renderModeName(mode));
    RenderParams params = paramsFor(mode);
    s.functional.threshold = 0.5 * p.activity.threshold;
    expectSamePicture(reference, fast, s, cam, params, m + " dual coding");
    params.stepVoxels = 0.5;  // the kernel corrects the map's opacity for the step itself
    expectSamePicture(reference, fast, s, cam, params, m + " dual coding, step 0.5");
    params.stepVoxels = 1;
    s.functional.thresholdFloor = 0.4;
    expectSamePicture(reference, fast, s, cam, params, m + " dual coding, transparent threshold");
    s.functional.thresholdFloor = 1;
  }
  // The map decides: without it the same scene draws another picture.
  Frame with(96, 96), without(96, 96);
  reference.renderScene(s, cam, paramsFor(RenderMode::Functional), with);
  s.functional.opacityMap = nullptr;
  reference.renderScene(s, cam, paramsFor(RenderMode::Functional), without);
  double difference = 0;
  for (std::size_t i = 0; i < with.rgba.size(); ++i)
    difference = std::max(difference, double(std::abs(with.rgba[i] - without.rgba[i])));
  EXPECT_GT(difference * 255, 20);
}

TEST(FastVsReference, FloatAnatomyLinearLayoutAndPartialPackets) {
  // Non-integer anatomy takes the float bricks (integer data takes int16), the linear layout
  // reads the volume itself, and a 97×61 frame leaves packets of rays partly outside the image.
  const std::string dir = test::syntheticDataset(1);
  Pair p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  for (float& v : p.anatomy.voxels) v = v * 1.37f + 0.25f;
  test::TestScene t;
  t.link();
  t.scene.anatomy.volume = &p.anatomy;
  t.scene.anatomy.window = defaultWindow(p.anatomy, 0, 0);
  t.scene.anatomy.opacityScale = 0.08;
  showActivity(t.scene.functional, p, 35);
  t.scene.functional.opacityScale = 0.6;
  cpu::ReferenceRenderer reference;
  for (bool bricked : {true, false}) {
    cpu::FastRenderer fast;
    fast.setBrickedLayout(bricked);
    for (RenderMode mode : {RenderMode::Structural, RenderMode::Combined}) {
      const RenderParams params = paramsFor(mode);
      const OrbitCamera cam = turnedCamera(p.anatomy.grid, 40, 15);
      expectSamePicture(reference, fast, t.scene, cam, params,
                        std::string(renderModeName(mode)) + (bricked ? " bricked" : " linear"), 97,
                        61);
    }
  }
}

TEST(FastVsReference, AnatomyHeldAsBricksDrawsTheSamePicture) {
  // loadData keeps the anatomy only as bricks: both renderers, both layouts, draw from them
  // exactly what they draw from the float volume.
  const std::string dir = test::syntheticDataset(1);
  Pair p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  Warnings w;
  const Volume held =
      loadStructuralVolume(dir + "/anat.nii.gz", w, {}, nullptr, VolumeStorage::Bricked);
  ASSERT_TRUE(held.isBricked());
  ASSERT_TRUE(held.bricked->isCompact());
  test::TestScene t;
  t.link();
  t.scene.anatomy.window = defaultWindow(p.anatomy, 0, 0);
  EXPECT_EQ(defaultWindow(held, 0, 0).min, t.scene.anatomy.window.min);
  EXPECT_EQ(defaultWindow(held, 0, 0).max, t.scene.anatomy.window.max);
  showActivity(t.scene.functional, p, 35);
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer bricked, linear;
  linear.setBrickedLayout(false);
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Combined}) {
    const RenderParams params = paramsFor(mode);
    const OrbitCamera cam = turnedCamera(p.anatomy.grid, 130);
    for (Renderer* r : std::initializer_list<Renderer*>{&reference, &bricked, &linear}) {
      Frame a(64, 64), b(64, 64);
      t.scene.anatomy.volume = &p.anatomy;
      r->renderScene(t.scene, cam, params, a);
      t.scene.anatomy.volume = &held;
      r->renderScene(t.scene, cam, params, b);
      EXPECT_EQ(a.rgba, b.rgba) << renderModeName(mode);
      EXPECT_GT(*std::max_element(a.rgba.begin(), a.rgba.end()), 0.1f) << "a picture";
    }
  }
}

/// Synth dataset 1 loaded into `p`, shown by `t` at time 35.
void showSynthDataset1(Pair& p, test::TestScene& t) {
  const std::string dir = test::syntheticDataset(1);
  p = loadPair(dir + "/anat.nii.gz", dir + "/func.nii.gz");
  t.link();
  t.scene.anatomy.volume = &p.anatomy;
  t.scene.anatomy.window = defaultWindow(p.anatomy, 0, 0);
  showActivity(t.scene.functional, p, 35);
}

/// The largest difference of any channel of any pixel.
double largestDifference(const Frame& a, const Frame& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    worst = std::max(worst, double(std::abs(a.rgba[i] - b.rgba[i])));
  return worst;
}

TEST(FastVsReference, SkippingChangesNothing) {
  Pair p;
  test::TestScene t;
  ASSERT_NO_FATAL_FAILURE(showSynthDataset1(p, t));
  cpu::FastRenderer skipping, plain;
  plain.setEmptySpaceSkipping(false);
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined}) {
    const RenderParams params = paramsFor(mode);
    const OrbitCamera cam = turnedCamera(p.anatomy.grid, 200);
    Frame a(128, 128), b(128, 128);
    skipping.renderScene(t.scene, cam, params, a);
    plain.renderScene(t.scene, cam, params, b);
    // Each lane is one ray and a skipped sample would have added exactly nothing, so the
    // pictures are the same to the bit.
    EXPECT_EQ(largestDifference(a, b), 0.0) << renderModeName(mode);
    EXPECT_GT(skipping.lastFrameSamples(), 0);
    EXPECT_LT(skipping.lastFrameSamples(), plain.lastFrameSamples()) << "skipping must skip";
    // The tiles no visible cell projects to are the background, cast by no ray.
    EXPECT_EQ(plain.lastFrameTilesCast(), 64);
    EXPECT_LT(skipping.lastFrameTilesCast(), 64) << renderModeName(mode);
    EXPECT_GT(skipping.lastFrameTilesCast(), 0) << renderModeName(mode);
  }
}

TEST(FastVsReference, PacketCeilingTakesEverySampleAndDrawsTheSamePicture) {
  // The ceiling `bench --ceiling` measures the kernel against: the same packets with nothing
  // skipped and nothing terminated. With termination and skipping off in the kernel too, both
  // composite the same samples in the same order: the same picture to the bit.
  Pair p;
  test::TestScene t;
  ASSERT_NO_FATAL_FAILURE(showSynthDataset1(p, t));
  cpu::FastRenderer kernel, ceiling;
  kernel.setEmptySpaceSkipping(false);
  ceiling.setPacketCeiling(true);
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Combined}) {
    RenderParams params = paramsFor(mode);
    params.terminateAt = 1.0;
    const OrbitCamera cam = turnedCamera(p.anatomy.grid, 30, 20);
    Frame a(97, 61), b(97, 61);  // partial packets at the right and bottom edges
    kernel.renderScene(t.scene, cam, params, a);
    ceiling.renderScene(t.scene, cam, params, b);
    EXPECT_EQ(largestDifference(a, b), 0.0) << renderModeName(mode);
    // Every sample of every ray in the box, as the kernel takes them with nothing left out.
    EXPECT_EQ(ceiling.lastFrameSamples(), kernel.lastFrameSamples()) << renderModeName(mode);
  }
  // With the defaults (skipping, termination at 0.99) the kernel takes far fewer samples.
  cpu::FastRenderer defaults;
  Frame c(97, 61);
  const OrbitCamera cam = turnedCamera(p.anatomy.grid, 30, 20);
  defaults.renderScene(t.scene, cam, paramsFor(RenderMode::Structural), c);
  ceiling.renderScene(t.scene, cam, paramsFor(RenderMode::Structural), c);
  EXPECT_LT(2 * defaults.lastFrameSamples(), ceiling.lastFrameSamples());
}

TEST(FastVsReference, OverlaysOnTheirOwnGridsInEveryModeStepAndBlend) {
  Pair p;
  test::TestScene t;
  ASSERT_NO_FATAL_FAILURE(showSynthDataset1(p, t));
  test::OverlayFixture o(p.anatomy.grid);
  t.scene.overlays = o.layers;
  t.scene.anatomy.shading = true;
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (const LayerBlend blend : {LayerBlend::Over, LayerBlend::Add, LayerBlend::Max})
    for (RenderMode mode : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined})
      for (double step : {1.0, 2.0}) {
        t.scene.overlays[1].blend = blend;
        RenderParams params = paramsFor(mode);
        params.stepVoxels = step;
        const std::string where = std::string(layerBlendName(blend)) + " " +
                                  std::string(renderModeName(mode)) + " step " +
                                  std::to_string(step);
        expectSamePicture(reference, fast, t.scene, turnedCamera(p.anatomy.grid, 60, 20), params,
                          where);
        if (blend == LayerBlend::Over && step == 1) {  // clipped, and a cutaway
          params.clipPlanes = {{{1, 0, 0}, 5}, {{0, 0, -1}, 0}};
          expectSamePicture(reference, fast, t.scene, turnedCamera(p.anatomy.grid, 200, -30),
                            params, where + " clipped");
        }
      }
}

TEST(FastVsReference, ShowThroughOnTheSynthDataset) {
  Pair p;
  test::TestScene t;
  ASSERT_NO_FATAL_FAILURE(showSynthDataset1(p, t));
  t.scene.anatomy.shading = true;
  t.scene.anatomy.opacityScale = 0.3;
  t.scene.showThroughMm = 40;
  t.scene.functional.threshold *= 0.6;  // plenty of activity, at many depths
  cpu::ReferenceRenderer reference;
  cpu::FastRenderer fast;
  for (double step : {1.0, 2.0})
    for (const auto& view : {std::array{60.0, 20.0}, std::array{200.0, -30.0}}) {
      RenderParams params = paramsFor(RenderMode::Combined);
      params.stepVoxels = step;
      expectSamePicture(reference, fast, t.scene, turnedCamera(p.anatomy.grid, view[0], view[1]),
                        params, "show-through step " + std::to_string(step));
    }
}

TEST(FastVsReference, OverlaysAreSkippedPerLayerAndSkippingChangesNothing) {
  Pair p;
  test::TestScene t;
  ASSERT_NO_FATAL_FAILURE(showSynthDataset1(p, t));
  test::OverlayFixture o(p.anatomy.grid);
  cpu::FastRenderer skipping, plain;
  plain.setEmptySpaceSkipping(false);
  for (RenderMode mode : {RenderMode::Structural, RenderMode::Functional, RenderMode::Combined}) {
    const RenderParams params = paramsFor(mode);
    const OrbitCamera cam = turnedCamera(p.anatomy.grid, 200);
    Frame without(128, 128), a(128, 128), b(128, 128);
    t.scene.overlays.clear();
    skipping.renderScene(t.scene, cam, params, without);
    const std::int64_t samplesWithout = skipping.lastFrameSamples();
    t.scene.overlays = o.layers;
    skipping.renderScene(t.scene, cam, params, a);
    plain.renderScene(t.scene, cam, params, b);
    EXPECT_EQ(largestDifference(a, b), 0.0) << renderModeName(mode);
    EXPECT_GT(largestDifference(a, without), 0.05) << renderModeName(mode) << ": layers show";
    // The layers are small: the frame takes few samples more than without them.
    EXPECT_LT(skipping.lastFrameSamples(), plain.lastFrameSamples()) << renderModeName(mode);
    if (mode != RenderMode::Functional)
      EXPECT_LT(skipping.lastFrameSamples(), samplesWithout * 1.3) << renderModeName(mode);
  }
}

TEST(FastKernel, TakesOnlyTheVolumesItsGathersCanAddress) {
  // 32-bit gathers: float element indices, or int16 byte offsets, below 2^31; a volume past that
  // goes to the reference path (the fast renderer checks this before the kernel runs).
  auto volume = [](std::int32_t n, bool bricked, bool compact) {
    static const std::int16_t anyVoxels[1] = {0};
    cpu::KernelVolume v;
    v.dims[0] = v.dims[1] = v.dims[2] = n;
    v.bricked = bricked;
    v.bricks[0] = v.bricks[1] = (n + 7) / 8;
    v.compact = compact ? anyVoxels : nullptr;
    return v;
  };
  EXPECT_TRUE(cpu::gathersReach(volume(1000, false, false)));   // 1.0e9 elements
  EXPECT_FALSE(cpu::gathersReach(volume(1291, false, false)));  // 2.15e9
  EXPECT_TRUE(cpu::gathersReach(volume(900, true, true)));      // 113³ bricks: 2.10e9 bytes
  EXPECT_FALSE(cpu::gathersReach(volume(920, true, true)));     // 115³ bricks: 2.22e9 bytes
  EXPECT_TRUE(cpu::gathersReach(volume(920, true, false)));     // the same as float elements
}

}  // namespace
}  // namespace boldray
