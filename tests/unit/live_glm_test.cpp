// The live model against the offline fit of the same volumes: after N volumes, LiveGlm's z (and
// β, variance) of a task contrast equal those of a GlmAccumulator over makeDesign's design of N
// rows with polynomial drift of liveDriftOrder(N) — OLS and AR(1), with and without an HRF's
// derivatives and confounds — and the drift order grows as SPM's cosine count does. The run
// passes the events' end (144 frames), so the task columns are made longer once on the way.
// Censored volumes leave the fit as if they had not been acquired.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "boldray/model/contrast.h"
#include "boldray/model/live_glm.h"

namespace boldray::model {
namespace {

constexpr double kTr = 2.0;
constexpr std::int64_t kVoxels = 200, kVolumes = 150;

/// A block run with drift, AR(1) noise and, in half the voxels, the task's response; and two
/// confound columns (slow motion-like courses) that some voxels carry too.
struct LiveRun {
  std::vector<Event> events = blockEvents(16, 16, 0, double(kVolumes) * kTr);
  std::vector<float> data;  ///< volume after volume
  std::vector<std::array<double, 2>> confounds;
};

LiveRun liveRun() {
  LiveRun run;
  const DesignMatrix d = makeDesign(run.events, kVolumes, kTr, {});
  std::mt19937 random(7);
  std::normal_distribution<double> normal(0, 1);
  for (std::int64_t t = 0; t < kVolumes; ++t)
    run.confounds.push_back({0.3 * std::sin(double(t) / 9), 0.1 * double(t % 17)});
  run.data.assign(std::size_t(kVolumes * kVoxels), 0);
  for (std::int64_t v = 0; v < kVoxels; ++v) {
    const double rho = 0.5 * double(v % 5) / 4, gain = v % 2 ? 6.0 : 0;
    double noise = 0;
    for (std::int64_t t = 0; t < kVolumes; ++t) {
      noise = rho * noise + 8 * normal(random);
      const auto i = std::size_t(t);
      run.data[std::size_t(t * kVoxels + v)] =
          float(900 + gain * d.columns[0][i] + 15 * std::cos(double(t) / 40 + double(v)) +
                4 * double(v % 3) * run.confounds[i][0] + noise);
    }
  }
  return run;
}

std::vector<std::int64_t> allVoxels() {
  std::vector<std::int64_t> all(kVoxels);
  for (std::int64_t v = 0; v < kVoxels; ++v) all[std::size_t(v)] = v;
  return all;
}

/// The offline model of the first `n` volumes, as `boldray glm --drift polynomial` fits it.
GlmFit offlineFit(const LiveRun& run, const DesignSpec& base, bool confounds, std::int64_t n,
                  NoiseModel noise, DesignMatrix& design) {
  DesignSpec spec = base;
  spec.drift = Drift::Polynomial;
  spec.driftOrder = liveDriftOrder(n, kTr, base);
  Confounds c;
  if (confounds) {
    c.names = {"trans_x", "rot_z"};
    c.columns.resize(2);
    for (std::int64_t t = 0; t < n; ++t)
      for (std::size_t k = 0; k < 2; ++k) c.columns[k].push_back(run.confounds[std::size_t(t)][k]);
  }
  design = makeDesign(run.events, n, kTr, spec, c);
  GlmAccumulator accumulator(design, allVoxels());
  for (std::int64_t t = 0; t < n; ++t) accumulator.add(t, &run.data[std::size_t(t * kVoxels)]);
  return accumulator.fit(noise, {.correctBias = true});
}

void expectLiveEqualsOffline(Hrf hrf, bool confounds, NoiseModel noise) {
  const LiveRun run = liveRun();
  DesignSpec spec;
  spec.hrf = hrf;
  LiveDesign live{run.events, kTr, spec, {}};
  if (confounds) live.confoundNames = {"trans_x", "rot_z"};
  LiveGlm model(live, allVoxels());
  for (std::int64_t n = 1; n <= kVolumes; ++n) {
    const auto t = std::size_t(n - 1);
    model.add(&run.data[t * kVoxels],
              confounds ? std::span<const double>(run.confounds[t]) : std::span<const double>());
    if (n != 40 && n != 97 && n != kVolumes) continue;
    SCOPED_TRACE("after " + std::to_string(n) + " volumes");
    ASSERT_TRUE(model.canFit());
    DesignMatrix offlineDesign;
    const GlmFit offline = offlineFit(run, spec, confounds, n, noise, offlineDesign);
    const DesignMatrix liveDesign = model.design();
    ASSERT_EQ(liveDesign.names, offlineDesign.names);
    ASSERT_EQ(liveDesign.rows, n);
    const GlmFit fit = model.fit(noise, {.correctBias = true});
    const std::vector<double> c = contrastWeights("task", liveDesign);
    const ContrastMaps ours = contrastMaps(fit, c), theirs = contrastMaps(offline, c);
    double largest = 0;
    for (std::size_t v = 0; v < ours.z.size(); ++v) {
      EXPECT_NEAR(ours.z[v], theirs.z[v], 1e-5) << "voxel " << v;
      EXPECT_NEAR(ours.effect[v], theirs.effect[v], 1e-6 * (1 + std::abs(theirs.effect[v])));
      EXPECT_EQ(fit.rho[v], offline.rho[v]) << "voxel " << v;
      largest = std::max(largest, double(std::abs(theirs.z[v])));
    }
    EXPECT_GT(largest, 3.0);  // the responding voxels show
  }
}

TEST(LiveGlm, OlsEqualsTheOfflineFitOfTheSameVolumes) {
  expectLiveEqualsOffline(Hrf::Spm, false, NoiseModel::Ols);
}

TEST(LiveGlm, Ar1EqualsTheOfflineFitOfTheSameVolumes) {
  expectLiveEqualsOffline(Hrf::Spm, false, NoiseModel::Ar1);
}

TEST(LiveGlm, WithConfoundsAndAnHrfsDerivativesEqualsTheOfflineFit) {
  expectLiveEqualsOffline(Hrf::SpmDerivative, true, NoiseModel::Ols);
}

TEST(LiveGlm, CensoredVolumesLeaveTheFitAsIfTheyWereNeverThere) {
  // OLS: the fit of the other volumes, in the design of every frame less the censored rows.
  const LiveRun run = liveRun();
  const std::set<std::int64_t> censored = {10, 11, 33, 60, 61, 62};
  constexpr std::int64_t n = 90;
  LiveGlm model({run.events, kTr, {}, {}}, allVoxels());
  for (std::int64_t t = 0; t < n; ++t)
    model.add(&run.data[std::size_t(t * kVoxels)], {}, censored.contains(t));
  EXPECT_EQ(model.frames(), n);
  EXPECT_EQ(model.added(), n - std::int64_t(censored.size()));
  EXPECT_EQ(model.design().rows, n);
  DesignSpec spec;
  spec.drift = Drift::Polynomial;
  spec.driftOrder = liveDriftOrder(n, kTr, spec);
  const DesignMatrix full = makeDesign(run.events, n, kTr, spec);
  DesignMatrix kept = full;
  kept.rows = n - std::int64_t(censored.size());
  kept.frameTimes.clear();
  std::vector<float> data;
  for (auto& column : kept.columns) column.clear();
  for (std::int64_t t = 0; t < n; ++t) {
    if (censored.contains(t)) continue;
    for (std::size_t c = 0; c < full.columnCount(); ++c)
      kept.columns[c].push_back(full.columns[c][std::size_t(t)]);
    kept.frameTimes.push_back(full.frameTimes[std::size_t(t)]);
    data.insert(data.end(), run.data.begin() + t * kVoxels, run.data.begin() + (t + 1) * kVoxels);
  }
  GlmAccumulator offline(kept, allVoxels());
  for (std::int64_t t = 0; t < kept.rows; ++t) offline.add(t, &data[std::size_t(t * kVoxels)]);
  const GlmFit theirs = offline.fit(NoiseModel::Ols), ours = model.fit(NoiseModel::Ols);
  EXPECT_EQ(ours.degreesOfFreedom(), theirs.degreesOfFreedom());
  const std::vector<double> c = contrastWeights("task", model.design());
  const ContrastMaps a = contrastMaps(ours, c), b = contrastMaps(theirs, c);
  for (std::size_t v = 0; v < a.z.size(); ++v) EXPECT_NEAR(a.z[v], b.z[v], 1e-5) << "voxel " << v;
}

TEST(LiveGlm, TheDriftOrderGrowsAsSpmsCosineCount) {
  const DesignSpec spec;  // 128 s
  EXPECT_EQ(liveDriftOrder(10, 2, spec), 1);
  EXPECT_EQ(liveDriftOrder(64, 2, spec), 2);   // 256 s: 2 cosines
  EXPECT_EQ(liveDriftOrder(160, 2, spec), 5);  // 320 s
  EXPECT_EQ(liveDriftOrder(10000, 2, spec), kMaxLiveDriftOrder);
  // The same count makeDesign's cosine basis has.
  for (std::int64_t n : {64, 100, 160, 250}) {
    const DesignMatrix d = makeDesign(blockEvents(20, 20, 0, 500), n, 2, spec);
    const auto cosines = std::count(d.kinds.begin(), d.kinds.end(), ColumnKind::Drift);
    EXPECT_EQ(liveDriftOrder(n, 2, spec), std::max<std::int64_t>(1, cosines)) << n;
  }
}

TEST(LiveGlm, TooFewVolumesCannotBeFittedAndBadInputIsRefused) {
  const LiveRun run = liveRun();
  LiveGlm model({run.events, kTr, {}, {}}, allVoxels());
  // The run starts with 16 s of rest: the task's regressor is 0 until its first block has
  // begun, so the design (task, drift_1, constant) is rank deficient before.
  std::int64_t first = 0;
  for (std::int64_t t = 0; t < 20 && first == 0; ++t) {
    model.add(&run.data[std::size_t(t) * kVoxels]);
    if (model.canFit())
      first = t + 1;
    else
      EXPECT_THROW(model.fit(NoiseModel::Ols), Error) << "after " << t + 1 << " volumes";
  }
  EXPECT_GT(first, 8);  // 8 volumes of rest
  const DesignMatrix d = model.design();
  EXPECT_GT(*std::max_element(d.columns[0].begin(), d.columns[0].end()), 0);
  EXPECT_NO_THROW(model.fit(NoiseModel::Ols));
  const double values[] = {1.0};
  EXPECT_THROW(model.add(&run.data[0], values), Error);  // a confound the model has not
  EXPECT_THROW(LiveGlm({run.events, 0, {}, {}}, allVoxels()), Error);
  EXPECT_THROW(LiveGlm({{}, kTr, {}, {}}, allVoxels()), Error);
}

}  // namespace
}  // namespace boldray::model
