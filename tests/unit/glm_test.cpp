// The GLM against nipy 0.5 (tests/oracle/nipy_glm.py): the same design and data, OLS and AR(1)
// fits, a contrast's effect, variance and z at every voxel; z from t deep into the tail against
// scipy; the fit's sufficient statistics against a direct computation; and bad designs.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "boldray/model/contrast.h"
#include "boldray/model/glm.h"
#include "boldray/model/threshold.h"
#include "boldray/volume/spatial_smoothing.h"
#include "support/test_support.h"

namespace boldray::model {
namespace {

struct TestRun {
  DesignMatrix design;
  std::int64_t voxels = 0;
  std::vector<float> data;  ///< time point after time point
};

/// A block design's run: half the voxels respond to the task, each with AR(1) noise of its own
/// coefficient (0 to 0.6), a slow drift and an offset, as real voxels do.
TestRun blockRun(std::int64_t n, std::int64_t voxels, unsigned seed) {
  TestRun run;
  run.voxels = voxels;
  run.design = makeDesign(blockEvents(20, 20, 0, double(n) * 2), n, 2.0, {});
  const std::vector<double>& task = run.design.columns[0];
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0, 1);
  run.data.assign(std::size_t(n * voxels), 0);
  for (std::int64_t v = 0; v < voxels; ++v) {
    const double rho = 0.6 * double(v % 7) / 6, offset = 800 + 5.0 * double(v % 50);
    const double gain = v % 2 == 0 ? 8.0 * double(v % 5) : 0;
    double noise = 0;
    for (std::int64_t t = 0; t < n; ++t) {
      noise = rho * noise + 10 * normal(random);
      const double drift = 20 * std::sin(double(t) / double(n) * 3 + double(v));
      run.data[std::size_t(t * voxels + v)] =
          float(offset + gain * task[std::size_t(t)] + drift + noise);
    }
  }
  return run;
}

GlmFit fitRun(const TestRun& run, NoiseModel noise, bool correctArBias = false) {
  std::vector<std::int64_t> all(std::size_t(run.voxels));
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = std::int64_t(v);
  GlmAccumulator accumulator(run.design, all);
  for (std::int64_t t = 0; t < run.design.rows; ++t)
    accumulator.add(t, &run.data[std::size_t(t * run.voxels)]);
  return accumulator.fit(noise, {.bins = 100, .truncate = true, .correctBias = correctArBias});
}

nlohmann::json nipy(const TestRun& run, const std::vector<std::vector<double>>& rows) {
  const std::string dir = test::scratchDir("glm_oracle");
  writeDesignTsv(dir + "/design.tsv", run.design);
  std::ofstream(dir + "/data.f32", std::ios::binary)
      .write(reinterpret_cast<const char*>(run.data.data()),
             std::streamsize(run.data.size() * sizeof(float)));
  std::string w;
  for (const std::vector<double>& row : rows) {
    if (!w.empty()) w += ";";
    for (std::size_t i = 0; i < row.size(); ++i) w += (i ? "," : "") + std::to_string(row[i]);
  }
  return test::pythonOracle("nipy_glm.py", "'" + dir + "/design.tsv' '" + dir + "/data.f32' " +
                                               std::to_string(run.design.rows) + " " +
                                               std::to_string(run.voxels) + " '" + w + "'");
}

TEST(Glm, OlsEqualsNipysAtEveryVoxel) {
  const TestRun run = blockRun(160, 400, 1);
  const std::vector<double> c = contrastWeights("task", run.design);
  const ContrastMaps ours = contrastMaps(fitRun(run, NoiseModel::Ols), c);
  const nlohmann::json theirs = nipy(run, {c})["ols"];
  int active = 0;
  for (std::size_t v = 0; v < ours.z.size(); ++v) {
    const double z = theirs["z"][v], effect = theirs["effect"][v], variance = theirs["variance"][v];
    ASSERT_NEAR(ours.z[v], z, 1e-3) << "voxel " << v;
    ASSERT_NEAR(ours.effect[v], effect, 1e-4 * std::max(1.0, std::abs(effect))) << v;
    ASSERT_NEAR(ours.variance[v], variance, 1e-4 * variance) << v;
    active += z > 3.1;
  }
  EXPECT_GT(active, 100);  // the test sees activation, not only noise
}

TEST(Glm, Ar1EqualsNipysWhereTheBinsAgree) {
  const TestRun run = blockRun(160, 400, 2);
  const std::vector<double> c = contrastWeights("task", run.design);
  const GlmFit fit = fitRun(run, NoiseModel::Ar1);
  const ContrastMaps ours = contrastMaps(fit, c);
  const nlohmann::json theirs = nipy(run, {c})["ar1"];
  int sameBin = 0, otherBin = 0;
  double spreadOfRho = 0;
  for (std::size_t v = 0; v < ours.z.size(); ++v) {
    const int bin = theirs["bins"][v];
    spreadOfRho = std::max(spreadOfRho, double(fit.rho[v]));
    if (std::lround(fit.rho[v] * 100) != bin) {
      ++otherBin;  // ρ · 100 within rounding of a whole number: truncated to the next bin
      continue;
    }
    ++sameBin;
    const double z = theirs["z"][v];
    ASSERT_NEAR(ours.z[v], z, 1e-3) << "voxel " << v << ", ρ " << fit.rho[v];
  }
  EXPECT_GT(spreadOfRho, 0.3);  // the run's noise is autocorrelated, so the test means something
  EXPECT_LE(otherBin, 4) << sameBin << " voxels in the same bin";
}

// An F contrast over the task and the first drift column (rows joined by ';'): F and its z at
// every voxel as nipy's contrast_type="F".
TEST(Glm, FContrastEqualsNipysAtEveryVoxel) {
  const TestRun run = blockRun(160, 400, 3);
  const std::vector<std::vector<double>> rows = contrastRows("task;cosine01", run.design);
  ASSERT_EQ(rows.size(), 2u);
  const ContrastMaps ours = fContrastMaps(fitRun(run, NoiseModel::Ols), rows);
  const nlohmann::json theirs = nipy(run, rows)["ols"];
  EXPECT_EQ(ours.rows, 2u);
  int large = 0;
  for (std::size_t v = 0; v < ours.z.size(); ++v) {
    const double f = theirs["stat"][v], z = theirs["z"][v];
    ASSERT_NEAR(ours.f[v], f, 1e-4 * std::max(1.0, f)) << "voxel " << v;
    if (z < 8) ASSERT_NEAR(ours.z[v], z, 1e-3) << "voxel " << v;  // scipy's isf stops near 8.3
    large += z > 3.1;
  }
  EXPECT_GT(large, 100);  // the test sees effects, not only noise
  EXPECT_THROW(contrastRows("task;", run.design), Error);
  EXPECT_THROW(fContrastMaps(fitRun(run, NoiseModel::Ols), contrastRows("task;2*task", run.design)),
               Error);  // dependent rows
  EXPECT_EQ(contrastLabel("task;cosine01"), "taskAndCosine01");
}

TEST(Glm, ZFromTIsAccurateDeepIntoTheTail) {
  const std::vector<std::pair<double, double>> cases = {{0.5, 10}, {3.1, 150}, {-4, 40},  {8, 30},
                                                        {15, 100}, {40, 100},  {-25, 200}};
  std::string args;
  for (const auto& [t, dof] : cases) args += " " + std::to_string(t) + ":" + std::to_string(dof);
  const nlohmann::json scipy = test::pythonOracle("t_to_z.py", args);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double z = scipy[i];
    EXPECT_NEAR(zFromT(cases[i].first, cases[i].second), z, 1e-6 * std::max(1.0, std::abs(z)))
        << "t " << cases[i].first << ", dof " << cases[i].second;
  }
  EXPECT_GT(zFromT(40, 100), 10);  // 1 − cdf would have underflowed to z = ∞ or 8.3
  EXPECT_NEAR(pFromZ(3.1), 0.000967603, 1e-8);
}

TEST(Glm, TimePointsGoInOrderAndDesignsMustBeFullRank) {
  const TestRun run = blockRun(40, 3, 3);
  GlmAccumulator accumulator(run.design, {0, 1, 2});
  EXPECT_THROW(accumulator.add(1, run.data.data()), Error);
  accumulator.add(0, run.data.data());
  EXPECT_THROW(accumulator.fit(NoiseModel::Ols), Error);  // 1 of 40 time points

  Confounds twice{{"motion", "motion_copy"}, {run.design.columns[0], run.design.columns[0]}};
  const DesignMatrix collinear = makeDesign(blockEvents(20, 20, 0, 80), 40, 2.0, {}, twice);
  try {
    GlmAccumulator bad(collinear, {0});
    FAIL() << "a rank-deficient design was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank deficient: motion, motion_copy"), std::string::npos)
        << e.what();
  }
  DesignSpec cubic;
  cubic.drift = Drift::Polynomial;
  cubic.driftOrder = 3;
  const DesignMatrix shortRun = makeDesign(blockEvents(2, 2, 0, 8), 4, 2.0, cubic);
  try {
    GlmAccumulator tooShort(shortRun, {0});
    FAIL() << "a design of more regressors than time points was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("4 time points, the design 5 regressors"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(makeDesign({}, 40, 2.0, {}), Error);  // nothing to model
}

TEST(Contrast, ExpressionsOverTheDesignsNames) {
  DesignSpec spec;
  spec.drift = Drift::None;
  std::vector<Event> events = {{0, 10, 1, "faces", 0}, {20, 10, 1, "houses", 0}};
  const DesignMatrix d = makeDesign(events, 30, 2, spec);
  EXPECT_EQ(contrastWeights("faces", d), (std::vector<double>{1, 0, 0}));
  EXPECT_EQ(contrastWeights("faces - houses", d), (std::vector<double>{1, -1, 0}));
  EXPECT_EQ(contrastWeights("0.5*faces+0.5*houses", d), (std::vector<double>{0.5, 0.5, 0}));
  EXPECT_EQ(contrastWeights("-2 * houses + faces", d), (std::vector<double>{1, -2, 0}));
  try {
    contrastWeights("faces-cars", d);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'cars' is not a column of the design (faces, houses, "
                                         "constant)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(contrastWeights("faces houses", d), Error);
  EXPECT_THROW(contrastWeights("", d), Error);
  EXPECT_EQ(contrastLabel("faces-houses"), "facesMinusHouses");
  EXPECT_EQ(contrastLabel("0.5*a+0.5*b"), "0p5TimesAPlus0p5TimesB");
}

TEST(Threshold, HeightControlsPassTheVoxelsTheirRulesName) {
  // Benjamini and Hochberg's step-up rule, worked by hand: m = 5, q = 0.05 gives the bounds
  // 0.01, 0.02, 0.03, 0.04, 0.05; the largest k with p_(k) ≤ k q / m is 3 (0.03 ≤ 0.03), though
  // p_(2) = 0.025 is above its own bound.
  const std::vector<float> p = {0.5f, 0.005f, 0.025f, 0.03f, 0.9f};
  const std::vector<float> z = {0.0f, 2.6f, 1.96f, 1.88f, -1.3f};
  EXPECT_FLOAT_EQ(float(fdrCutoff(p, 0.05)), 0.03f);
  EXPECT_EQ(passingVoxels({HeightControl::Fdr, 0.05}, z, p),
            (std::vector<std::uint8_t>{0, 1, 1, 1, 0}));
  EXPECT_EQ(fdrCutoff(std::vector<float>{0.2f, 0.9f}, 0.05), -1);    // none
  EXPECT_EQ(passingVoxels({HeightControl::Bonferroni, 0.05}, z, p),  // p ≤ 0.01
            (std::vector<std::uint8_t>{0, 1, 0, 0, 0}));
  EXPECT_EQ(passingVoxels({HeightControl::P, 0.03}, z, p),
            (std::vector<std::uint8_t>{0, 1, 1, 1, 0}));
  EXPECT_EQ(passingVoxels({HeightControl::Z, 1.9}, z, p),
            (std::vector<std::uint8_t>{0, 1, 1, 0, 0}));
  EXPECT_EQ(heightThresholdText({HeightControl::Fdr, 0.05}), "FDR q < 0.05");
}

TEST(Threshold, ClusterExtentFollowsRandomFieldTheory) {
  // Friston et al. 1994's formulas worked in Python (scipy's norm.sf for Φc): 33 voxels at z 3.1
  // over 50 000 voxels of FWHM 3; 98 at z 2.3 over 200 000 of FWHM 2.5; 335 when 500 voxels pass
  // (more than the 48 the normal's tail expects).
  EXPECT_EQ(clusterExtentForFwe(3.1, 50000, {3, 3, 3}, 0), 33);
  EXPECT_EQ(clusterExtentForFwe(2.3, 200000, {2.5, 2.5, 2.5}, 0), 98);
  EXPECT_EQ(clusterExtentForFwe(3.1, 50000, {3, 3, 3}, 500), 335);
  EXPECT_EQ(clusterExtentForFwe(3.1, 50000, {0.5, 3, 3}, 0), 0);  // too rough for the theory
}

TEST(Smoothing, EqualsScipysGaussianFilterInVoxelUnits) {
  // An anisotropic grid (3 × 3.5 × 4 mm) small enough that the kernel reaches past every edge.
  Volume v;
  v.grid = Grid::make({9, 7, 5}, Mat4::scale({3, 3.5, 4}), TransformSource::Sform);
  std::mt19937 random(7);
  std::normal_distribution<float> noise(100, 10);
  for (std::int64_t i = 0; i < v.grid.voxelCount(); ++i) v.voxels.push_back(noise(random));
  const std::string path = test::scratchDir("smoothing") + "/data.f32";
  test::writeBytes(path,
                   std::vector<std::uint8_t>(
                       reinterpret_cast<const std::uint8_t*>(v.voxels.data()),
                       reinterpret_cast<const std::uint8_t*>(v.voxels.data() + v.voxels.size())));
  const double fwhm = 6;
  const GaussianKernel kernel = gaussianKernel(fwhm, v.grid);
  const double toSigma = 1 / std::sqrt(8 * std::log(2.0));
  const nlohmann::json scipy = test::pythonOracle(
      "gaussian_filter.py", "'" + path + "' 9 7 5 " + std::to_string(fwhm * toSigma / 3) + " " +
                                std::to_string(fwhm * toSigma / 3.5) + " " +
                                std::to_string(fwhm * toSigma / 4));
  const Volume original = v;
  smoothVolume(v, kernel);
  ASSERT_EQ(scipy.size(), v.voxels.size());
  for (std::size_t i = 0; i < v.voxels.size(); ++i) {
    EXPECT_NEAR(v.voxels[i], scipy[i].get<double>(), 1e-4) << i;
    // One voxel's sum alone is the volume's (in double: within float rounding).
    if (i % 37 == 0)
      EXPECT_NEAR(
          smoothedAt(kernel, v.grid.dims, std::int64_t(i),
                     [&](std::int64_t j) { return double(original.voxels[std::size_t(j)]); }),
          v.voxels[i], 1e-3)
          << i;
  }
  EXPECT_TRUE(gaussianKernel(0, v.grid).empty());
  EXPECT_THROW(gaussianKernel(-1, v.grid), Error);
}

}  // namespace
}  // namespace boldray::model
