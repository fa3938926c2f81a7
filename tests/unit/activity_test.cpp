// Activity beyond the paper: z-score and percent change of a known series, rest-block
// baselines of a synthetic block design, temporal smoothing, cluster removal on a map with
// known cluster sizes, and interpolation between time points.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <utility>

#include "boldray/volume/activity.h"
#include "support/test_support.h"

namespace boldray {
namespace {

/// A float32 run of `n` time points on a 4×3×2 grid, voxel i at time t = f(i, t).
template <typename F>
FunctionalSeries makeSeries(std::int64_t n, double tr, F&& f) {
  io::NiftiWriteSpec spec;
  spec.dims = {4, 3, 2, n};
  spec.datatype = io::DataType::Float32;
  spec.repetitionTimeSeconds = tr;
  std::vector<double> values;
  for (std::int64_t t = 0; t < n; ++t)
    for (int i = 0; i < 24; ++i) values.push_back(f(i, t));
  const std::string path = test::scratchDir("activity") + "/run.nii";
  io::writeNifti(path, spec, test::encodeVoxels(values, io::DataType::Float32));
  Warnings w;
  return FunctionalSeries::load(path, TimePointStorage::Preload, w);
}

TEST(Activity, ZScoreAndPercentChangeOfAKnownSeries) {
  // Baseline volumes 0..3 of voxel i: 100 + i + {−1, +1, −1, +1}: mean 100 + i, σ = 2/√3.
  auto value = [](int i, std::int64_t t) {
    if (t < 4) return 100.0 + i + (t % 2 ? 1.0 : -1.0);
    return 100.0 + i + 5.0 * (t - 3);
  };
  FunctionalSeries run = makeSeries(8, 2, value);
  ActivitySpec spec;
  spec.baselineVolumes = 4;
  spec.measure = ActivityMeasure::ZScore;
  const std::vector<Volume> z = computeActivity(run, spec);
  spec.measure = ActivityMeasure::PercentChange;
  const std::vector<Volume> psc = computeActivity(run, spec);
  const double sigma = 2 / std::sqrt(3.0);
  for (std::int64_t t = 0; t < 8; ++t)
    for (int i = 0; i < 24; ++i) {
      const double mean = 100.0 + i, d = value(i, t) - mean;
      EXPECT_NEAR(z[t].voxels[i], d / sigma, 1e-4) << "t " << t << " voxel " << i;
      EXPECT_NEAR(psc[t].voxels[i], 100 * d / mean, 1e-4) << "t " << t << " voxel " << i;
    }
  spec.measure = ActivityMeasure::ZScore;
  spec.baselineVolumes = 1;  // one volume has no spread
  EXPECT_THROW(computeActivity(run, spec), Error);
}

TEST(Activity, RestBlocksOfABlockDesign) {
  // TR 2 s, 10 s rest / 10 s task from t = 0, lag 4 s: rest volumes are those at 0–8 s, and
  // 24–28 s (20–22 s is still inside the lag after the task block), 44–48 s, …
  const std::vector<bool> rest = restFromBlocks(30, 2, 10, 10, 0, 4);
  for (std::int64_t t = 0; t < 30; ++t) {
    const double s = 2.0 * t, phase = std::fmod(s, 20.0);
    const bool expected = phase < 10 && (s < 20 || phase >= 4);
    EXPECT_EQ(rest[t], expected) << "volume " << t << " at " << s << " s";
  }
  // A series that is 50 in rest and 80 in task: the rest baseline is 50, whatever the lag.
  FunctionalSeries run = makeSeries(
      30, 2, [](int, std::int64_t t) { return std::fmod(2.0 * t, 20.0) < 10 ? 50.0 : 80.0; });
  ActivitySpec spec;
  spec.baseline = BaselineKind::RestBlocks;
  spec.rest = rest;
  const std::vector<Volume> a = computeActivity(run, spec);
  EXPECT_FLOAT_EQ(a[0].voxels[5], 0);
  EXPECT_FLOAT_EQ(a[7].voxels[5], 30);  // 14 s: task
  EXPECT_FLOAT_EQ(baselineVolume(run, spec).voxels[3], 50);
}

TEST(Activity, RestFromEventsTsv) {
  const std::string path = test::scratchDir("events") + "/events.tsv";
  std::ofstream(path) << "onset\tduration\ttrial_type\n10\t6\tmotor\n30.0\t4\tmotor\n";
  const std::vector<bool> rest = restFromEventsTsv(path, 25, 2, 2);
  for (std::int64_t t = 0; t < 25; ++t) {
    const double s = 2.0 * t;
    const bool inEvent = (s >= 10 && s < 18) || (s >= 30 && s < 36);
    EXPECT_EQ(rest[t], !inEvent) << s << " s";
  }
  std::ofstream(path) << "start\tduration\n1\t2\n";
  EXPECT_THROW(restFromEventsTsv(path, 25, 2), Error);
}

TEST(Activity, RollingBaselineIsTheMeanOfTheWindowBefore) {
  FunctionalSeries run = makeSeries(6, 1, [](int i, std::int64_t t) { return i + t * t; });
  ActivitySpec spec;
  spec.baseline = BaselineKind::Rolling;
  spec.rollingWindow = 2;
  const std::vector<Volume> a = computeActivity(run, spec);
  EXPECT_FLOAT_EQ(a[0].voxels[2], 0);                    // its own baseline
  EXPECT_FLOAT_EQ(a[1].voxels[2], 1);                    // 1 − 0
  EXPECT_FLOAT_EQ(a[4].voxels[2], 16 - (4 + 9) / 2.0f);  // 16 − mean(4, 9)
}

TEST(Activity, TemporalSmoothingKeepsConstantsAndAveragesNeighbours) {
  std::vector<Volume> series(5);
  for (std::int64_t t = 0; t < 5; ++t) series[t].voxels = {7.0f, t == 2 ? 3.0f : 0.0f};
  smoothOverTime(series, TemporalSmoothing::MovingAverage, 3);
  for (const Volume& v : series) EXPECT_FLOAT_EQ(v.voxels[0], 7);
  EXPECT_FLOAT_EQ(series[1].voxels[1], 1);
  EXPECT_FLOAT_EQ(series[2].voxels[1], 1);
  EXPECT_FLOAT_EQ(series[0].voxels[1], 0);  // edge: mean of t 0 and 1
  // An impulse far from the ends (every output it reaches has its whole kernel): the kernel's
  // mass is conserved and its shape is exp(−o²/2σ²).
  std::vector<Volume> g(15);
  for (std::int64_t t = 0; t < 15; ++t) g[t].voxels = {t == 7 ? 1.0f : 0.0f};
  smoothOverTime(g, TemporalSmoothing::Gaussian, 2.3548);  // σ = 1 volume
  double sum = 0;
  for (const Volume& v : g) sum += v.voxels[0];
  EXPECT_NEAR(sum, 1, 1e-6);
  EXPECT_NEAR(g[8].voxels[0] / g[7].voxels[0], std::exp(-0.5), 1e-6);
  EXPECT_NEAR(g[9].voxels[0] / g[7].voxels[0], std::exp(-2.0), 1e-6);
}

TEST(Activity, MadeATimePointAtATimeAsTheWholeRunWouldBe) {
  // Smoothing over time, a rolling baseline and a z-score, made for one time point at a time
  // from the run: exactly what the whole run smoothed at once (smoothOverTime) and measured
  // against the mean and σ of each window gives; and a voxel's course is the same values.
  FunctionalSeries run = makeSeries(
      12, 2, [](int i, std::int64_t t) { return 100.0 + i + 3.0 * std::sin(0.9 * t + i) + t % 3; });
  ActivitySpec spec;
  spec.baseline = BaselineKind::Rolling;
  spec.rollingWindow = 3;
  spec.measure = ActivityMeasure::ZScore;
  spec.smoothing = TemporalSmoothing::Gaussian;
  spec.smoothingWidth = 2;
  std::vector<Volume> smoothed;
  for (std::int64_t t = 0; t < 12; ++t) smoothed.push_back(run.convertedVolume(t));
  smoothOverTime(smoothed, spec.smoothing, spec.smoothingWidth);
  const ActivitySource source(run, spec);
  Volume made;
  for (std::int64_t t = 0; t < 12; ++t) {
    source.compute(t, made);
    const std::int64_t first = std::max<std::int64_t>(0, t - 3), count = t == 0 ? 1 : t - first;
    for (int i = 0; i < 24; ++i) {
      double mean = 0, sigma = 0;
      for (std::int64_t p = t == 0 ? 0 : first; p < (t == 0 ? 1 : t); ++p)
        mean += smoothed[p].voxels[i];
      mean /= double(count);
      for (std::int64_t p = first; p < t && count > 1; ++p) {
        const double d = smoothed[p].voxels[i] - mean;
        sigma += d * d;
      }
      sigma = count > 1 ? std::sqrt(sigma / double(count - 1)) : 0;
      const double d = smoothed[t].voxels[i] - mean;
      const float expected = sigma > 1e-6 * std::abs(mean) ? static_cast<float>(d / sigma) : 0.0f;
      EXPECT_EQ(made.voxels[i], expected) << "t " << t << " voxel " << i;
    }
  }
  for (int i : {0, 13, 23}) {
    const std::vector<float> course = source.course(i);
    for (std::int64_t t = 0; t < 12; ++t) {
      source.compute(t, made);
      EXPECT_EQ(course[t], made.voxels[i]) << "t " << t << " voxel " << i;
    }
  }
}

TEST(Activity, SmoothedTimePointsOfAnInt16RunAreTheWholeRunSmoothed) {
  // An int16 run (preloaded, yet held as stored: converted term by term, block by block, into
  // the SIMD sums; and on demand through the gzip index) with an odd voxel count over two
  // blocks, unscaled and scaled: each smoothed time point is exactly what smoothOverTime makes
  // of the whole run's converted volumes.
  const std::int64_t dims[3] = {41, 23, 9}, n = 9;  // 8487 voxels
  const std::int64_t voxels = dims[0] * dims[1] * dims[2];
  for (const double slope : {0.0, 0.37}) {
    io::NiftiWriteSpec spec;
    spec.dims = {dims[0], dims[1], dims[2], n};
    spec.datatype = io::DataType::Int16;
    spec.sclSlope = slope;
    spec.sclInter = slope == 0 ? 0 : -11.5;
    std::vector<double> values;
    for (std::int64_t t = 0; t < n; ++t)
      for (std::int64_t i = 0; i < voxels; ++i)
        values.push_back(double((i * 7919 + t * 104729) % 60001) - 30000);
    const std::string path = test::scratchDir("activity") + "/int16-run.nii";
    io::writeNifti(path, spec, test::encodeVoxels(values, io::DataType::Int16));
    io::writeNifti(path + ".gz", spec, test::encodeVoxels(values, io::DataType::Int16));
    Warnings w;
    FunctionalSeries run = FunctionalSeries::load(path, TimePointStorage::Preload, w);
    std::vector<Volume> smoothed;
    for (std::int64_t t = 0; t < n; ++t) smoothed.push_back(run.convertedVolume(t));
    smoothOverTime(smoothed, TemporalSmoothing::Gaussian, 3);
    const std::vector<double> weights = smoothingWeights(TemporalSmoothing::Gaussian, 3);
    const auto r = static_cast<std::int64_t>(weights.size() / 2);
    // Held, and read through the gzip index a time point at a time.
    const FunctionalSeries indexed =
        FunctionalSeries::load(path + ".gz", TimePointStorage::OnDemand, w);
    for (const FunctionalSeries* series : {&std::as_const(run), &indexed}) {
      Volume signal;
      for (std::int64_t t = 0; t < n; ++t) {
        std::vector<FunctionalSeries::WeightedTime> terms;  // as ActivitySource's
        for (std::int64_t o = -r; o <= r; ++o)
          if (t + o >= 0 && t + o < n) terms.push_back({t + o, weights[o + r]});
        series->weightedSumInto(terms, signal);
        ASSERT_EQ(signal.voxels.size(), std::size_t(voxels));
        std::int64_t differing = 0;
        for (std::int64_t i = 0; i < voxels; ++i)
          differing += signal.voxels[i] != smoothed[t].voxels[i];
        EXPECT_EQ(differing, 0) << (series == &run ? "held" : "indexed") << ", slope " << slope
                                << ", t " << t;
      }
    }
  }
}

TEST(Activity, ClusterRemovalKeepsOnlyLargeEnoughClusters) {
  // 10³ map: a 3×3×3 block (27 voxels), an 8-voxel bar, a single voxel, and two voxels that
  // touch only at a corner (one cluster for 26-connectivity, two for 6).
  Volume map;
  map.grid = Grid::make({10, 10, 10}, Mat4::identity());
  map.voxels.assign(1000, 0);
  auto at = [&](int x, int y, int z) -> float& { return map.voxels[x + 10 * (y + 10 * z)]; };
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) at(x, y, z) = 5;
  for (int x = 0; x < 8; ++x) at(x, 8, 8) = -5;  // negative: its own sign
  at(8, 1, 1) = 5;
  at(6, 5, 5) = 5;
  at(7, 6, 6) = 5;
  std::vector<std::int32_t> labels;
  std::vector<std::uint8_t> mask(1000);
  for (int i = 0; i < 1000; ++i) mask[i] = map.voxels[i] != 0;
  auto sizes = labelClusters(mask, map.grid.dims, 26, labels);
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<std::int64_t>{0, 1, 2, 8, 27}));
  sizes = labelClusters(mask, map.grid.dims, 6, labels);
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<std::int64_t>{0, 1, 1, 1, 8, 27}));

  std::vector<Volume> run{map};
  removeSmallClusters(run, 1, 1, {.minVoxels = 8, .connectivity = 26});
  EXPECT_EQ(run[0].voxels[0], 5);                   // the block stays
  EXPECT_EQ(run[0].voxels[0 + 10 * (8 + 80)], -5);  // the bar (8 voxels) stays
  EXPECT_EQ(run[0].voxels[8 + 10 * 11], 0);         // the single voxel goes
  EXPECT_EQ(run[0].voxels[6 + 10 * 55], 0);         // the corner pair goes
  run = {map};
  removeSmallClusters(run, 1, 1, {.minVoxels = 2, .connectivity = 26});
  EXPECT_EQ(run[0].voxels[6 + 10 * 55], 5);  // 2 voxels with 26-connectivity
  run = {map};
  removeSmallClusters(run, 1, 1, {.minVoxels = 2, .connectivity = 6});
  EXPECT_EQ(run[0].voxels[6 + 10 * 55], 0);  // but two singles with 6
  // Over the whole run: a voxel active at t = 0 and its neighbour at t = 1 make one cluster.
  Volume a = map, b = map;
  std::fill(a.voxels.begin(), a.voxels.end(), 0.0f);
  std::fill(b.voxels.begin(), b.voxels.end(), 0.0f);
  a.voxels[555] = 5;
  b.voxels[556] = 5;
  run = {a, b};
  removeSmallClusters(run, 1, 1, {.minVoxels = 2, .connectivity = 6, .wholeRun = true});
  EXPECT_EQ(run[0].voxels[555], 5);
  EXPECT_EQ(run[1].voxels[556], 5);
  run = {a, b};
  removeSmallClusters(run, 1, 1, {.minVoxels = 2, .connectivity = 6, .wholeRun = false});
  EXPECT_EQ(run[0].voxels[555], 0);
}

TEST(Activity, ClusterRemovalOfANoisyMapIsEachSignLabelledOnItsOwn) {
  // Noise over a 17×13×11 grid, half the voxels supra-threshold of one sign or the other, so
  // that clusters of both signs touch: against labelClusters of each sign's mask (the rule
  // the cluster table uses), at every connectivity and a range of sizes.
  Volume map;
  map.grid = Grid::make({17, 13, 11}, Mat4::identity());
  std::uint32_t state = 12345;
  for (std::int64_t i = 0; i < map.grid.voxelCount(); ++i) {
    state = state * 1664525u + 1013904223u;
    map.voxels.push_back(float(int(state >> 24) - 128) / 32);  // -4 .. 4
  }
  map.voxels[7] = std::nanf("");  // "no data" is never in a cluster
  const double positive = 1.5, negative = 2;
  for (const int connectivity : {6, 18, 26})
    for (const int minVoxels : {2, 5, 40}) {
      Volume expected = map;
      for (int s = 0; s < 2; ++s) {
        std::vector<std::uint8_t> mask(map.voxels.size());
        for (std::size_t i = 0; i < mask.size(); ++i)
          mask[i] = s == 0 ? map.voxels[i] >= positive : map.voxels[i] <= -negative;
        std::vector<std::int32_t> labels;
        const auto sizes = labelClusters(mask, map.grid.dims, connectivity, labels);
        for (std::size_t i = 0; i < mask.size(); ++i)
          if (mask[i] && sizes[std::size_t(labels[i])] < minVoxels) expected.voxels[i] = 0;
      }
      Volume got = map;
      removeSmallClusters(got, positive, negative,
                          {.minVoxels = minVoxels, .connectivity = connectivity});
      int cleared = 0;
      for (std::size_t i = 0; i < map.voxels.size(); ++i) {
        if (i == 7) continue;
        ASSERT_EQ(got.voxels[i], expected.voxels[i])
            << "voxel " << i << ", connectivity " << connectivity << ", size " << minVoxels;
        cleared += got.voxels[i] != map.voxels[i];
      }
      EXPECT_TRUE(std::isnan(got.voxels[7]));
      EXPECT_GT(cleared, 0) << connectivity << " " << minVoxels;  // the test removes something
      // A second map through the same thread's buffers gives the same again.
      Volume again = map;
      removeSmallClusters(again, positive, negative,
                          {.minVoxels = minVoxels, .connectivity = connectivity});
      for (std::size_t i = 0; i < map.voxels.size(); ++i)
        if (i != 7) {
          ASSERT_EQ(again.voxels[i], got.voxels[i]);
        }
    }
}

TEST(Activity, InterpolationAtHalfIsTheMeanOfTheNeighbours) {
  Volume a, b, out;
  a.voxels = {0, 2, -4, 10};
  b.voxels = {1, 6, 4, 10};
  interpolateVolumes(a, b, 0.5, out);
  for (std::size_t i = 0; i < a.voxels.size(); ++i)
    EXPECT_FLOAT_EQ(out.voxels[i], (a.voxels[i] + b.voxels[i]) / 2);
  interpolateVolumes(a, b, 0, out);
  EXPECT_EQ(out.voxels, a.voxels);
}

}  // namespace
}  // namespace boldray
