// Overlay layers in the engine: `--overlay FILE[:key=value,…]` parsed and written back, label
// outlines against scipy's binary erosion, label subsets and colours from the files mricron-data
// ships, and a study's scene with its layers.

#include <gtest/gtest.h>

#include <filesystem>

#include "boldray/engine/clusters.h"
#include "boldray/engine/overlays.h"
#include "boldray/engine/study.h"
#include "boldray/io/nifti_writer.h"
#include "support/test_support.h"

namespace boldray::engine {
namespace {

constexpr const char* kAal = "/usr/share/mricron/templates/aal.nii.gz";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(OverlayOptions, ParseAndWriteBack) {
  const OverlayOptions a = parseOverlay("zmap.nii.gz");
  EXPECT_EQ(a.path, "zmap.nii.gz");
  EXPECT_EQ(a, OverlayOptions{.path = "zmap.nii.gz"});
  const OverlayOptions b = parseOverlay(
      "/data/run:1/z.nii.gz:cmap=viridis,threshold=2.3,neg-threshold=4,opacity=0.25,sign=positive,"
      "threshold-mode=transparent,blend=max");
  EXPECT_EQ(b.path, "/data/run:1/z.nii.gz");  // a ':' in the path stays in it
  EXPECT_EQ(b.colormap, "viridis");
  EXPECT_EQ(b.threshold, 2.3);
  EXPECT_EQ(b.negativeThreshold, 4);
  EXPECT_EQ(b.opacity, 0.25);
  EXPECT_EQ(b.sign, ActivitySign::Positive);
  EXPECT_EQ(b.thresholdMode, ThresholdMode::Transparent);
  EXPECT_EQ(b.blend, LayerBlend::Max);
  const OverlayOptions c = parseOverlay("aal.nii.gz:labels=Precentral_L,Precentral_R,outline");
  EXPECT_TRUE(c.labels);
  EXPECT_TRUE(c.outline);
  EXPECT_EQ(c.labelNames, (std::vector<std::string>{"Precentral_L", "Precentral_R"}));
  EXPECT_TRUE(parseOverlay("aal.nii.gz:labels").labels);
  for (const OverlayOptions& o : {a, b, c, parseOverlay("aal.nii.gz:labels,neg-cmap=none")})
    EXPECT_EQ(parseOverlay(overlayText(o)), o) << overlayText(o);
}

TEST(OverlayOptions, BadKeysAndValuesAreNamed) {
  std::string m = errorOf([] { parseOverlay("z.nii:colour=red"); });
  EXPECT_NE(m.find("unknown key 'colour'"), std::string::npos) << m;  // not part of the path
  m = errorOf([] { parseOverlay("z.nii:cmap=hot,colour=red"); });
  EXPECT_NE(m.find("unknown key 'colour'"), std::string::npos) << m;
  EXPECT_NE(m.find("neg-threshold"), std::string::npos) << m;  // the keys it knows
  m = errorOf([] { parseOverlay("z.nii:threshold=high"); });
  EXPECT_NE(m.find("threshold=high is not a number"), std::string::npos) << m;
  m = errorOf([] { parseOverlay("z.nii:blend=multiply"); });
  EXPECT_NE(m.find("over, add, max"), std::string::npos) << m;
  m = errorOf([] { parseOverlay("z.nii:opacity=2"); });
  EXPECT_NE(m.find("opacity must be in 0..1"), std::string::npos) << m;
  m = errorOf([] { parseOverlay("z.nii:outline"); });
  EXPECT_NE(m.find("add the key labels"), std::string::npos) << m;
  m = errorOf([] { parseOverlay("z.nii:cmap"); });
  EXPECT_NE(m.find("cmap needs a value"), std::string::npos) << m;
}

/// A label image of three regions (a box, a ball, a one-voxel line) touching each other and
/// the lattice's edge, written as int16 NIfTI.
std::string writeLabels(const std::string& dir) {
  const Grid grid = Grid::make({14, 12, 10}, Mat4::identity());
  const Volume v = test::makeVolume(grid, [](double x, double y, double z) {
    if ((x - 9) * (x - 9) + (y - 6) * (y - 6) + (z - 5) * (z - 5) < 10) return 2.0;
    if (x < 6 && y > 2 && z < 7) return 1.0;
    if (y == 0 && z == 9) return 7.0;
    return 0.0;
  });
  io::NiftiWriteSpec spec;
  spec.dims = {14, 12, 10};
  spec.datatype = io::DataType::Int16;
  std::vector<double> values(v.voxels.begin(), v.voxels.end());
  const std::string path = dir + "/labels.nii.gz";
  io::writeNifti(path, spec, test::encodeVoxels(values, io::DataType::Int16));
  return path;
}

TEST(Overlays, OutlinesAreEachLabelMinusItsBinaryErosionAsScipyHasIt) {
  const std::string path = writeLabels(test::scratchDir("overlay_outline"));
  Warnings warnings;
  const auto data = loadOverlay(parseOverlay(path + ":labels,outline"), warnings);
  const Volume outline = labelOutline(data->volume);
  const nlohmann::json oracle = test::pythonOracle("label_outline.py", path);
  ASSERT_EQ(oracle.size(), outline.voxels.size());
  std::size_t onOutline = 0, inside = 0;
  for (std::size_t i = 0; i < outline.voxels.size(); ++i) {
    ASSERT_EQ(outline.voxels[i], oracle[i].get<double>()) << "voxel " << i;
    onOutline += outline.voxels[i] != 0;
    inside += data->volume.voxels[i] != 0 && outline.voxels[i] == 0;
  }
  EXPECT_GT(onOutline, 50u);
  EXPECT_GT(inside, 20u);  // the box and the ball have insides that the outline leaves out
  // No table beside the file: a palette, and a warning that says so.
  ASSERT_EQ(warnings.size(), 2u) << warnings.front();  // no label list, no colour table
  EXPECT_NE(warnings[1].find("no colour table"), std::string::npos) << warnings[1];
}

TEST(Overlays, LabelsPastALutsEntriesTakeThePaletteAndAWarning) {
  // Labels 1, 2, 7 and 300 (as FreeSurfer's and many atlases' numbers run past 255), and a .lut
  // beside the image: entry L for L ≤ 255; 300 would wrap onto 44 in mricron, a colour another
  // region may have; here it takes the palette's, and a warning says why.
  const std::string dir = test::scratchDir("overlay_lut_past_255");
  const Grid grid = Grid::make({6, 4, 3}, Mat4::identity());
  const Volume v = test::makeVolume(grid, [](double x, double, double z) {
    return x == 0 ? 1.0 : x == 1 ? 2.0 : x == 2 ? 7.0 : x == 3 && z == 1 ? 300.0 : 0.0;
  });
  io::NiftiWriteSpec spec;
  spec.dims = {6, 4, 3};
  spec.datatype = io::DataType::Int16;
  const std::string path = dir + "/regions.nii.gz";
  io::writeNifti(path, spec,
                 test::encodeVoxels(std::vector<double>(v.voxels.begin(), v.voxels.end()),
                                    io::DataType::Int16));
  std::vector<std::uint8_t> table(768, 0);  // red = the entry's number, no green or blue
  for (int i = 0; i < 256; ++i) table[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  test::writeBytes(dir + "/regions.nii.lut", table);
  Warnings warnings;
  const auto data = loadOverlay(parseOverlay(path + ":labels"), warnings);
  EXPECT_EQ(data->colours.at(7), (Rgb{7 / 255.0f, 0, 0}));
  const Rgb past = data->colours.at(300);
  EXPECT_NE(past, (Rgb{44 / 255.0f, 0, 0}));  // not the wrapped entry 300 − 256
  EXPECT_GT(past.g + past.b, 0.1f);           // a palette colour, not one of the table's reds
  bool said = false;
  for (const std::string& w : warnings)
    said = said || (w.find("1 labels above 255") != std::string::npos &&
                    w.find("regions.nii.lut") != std::string::npos);
  EXPECT_TRUE(said) << (warnings.empty() ? "no warning" : warnings.front());
}

TEST(Overlays, MricronsAtlasShowsTheNamedLabelsInItsLutColours) {
  if (!std::filesystem::exists(kAal)) GTEST_SKIP() << "mricron-data is not installed";
  Warnings warnings;
  const OverlayOptions o = parseOverlay(std::string(kAal) + ":labels=Precentral_L,outline");
  const auto data = loadOverlay(o, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_EQ(data->names.at(1), "Precentral_L");
  // aal.nii.lut, 256 reds then greens then blues: Precentral_L (1) is entry 1.
  const std::vector<std::uint8_t> bytes =
      test::readBytes("/usr/share/mricron/templates/aal.nii.lut");
  ASSERT_EQ(bytes.size(), 768u);
  EXPECT_EQ(data->colours.at(1),
            (Rgb{bytes[1] / 255.0f, bytes[257] / 255.0f, bytes[513] / 255.0f}));
  OverlayResources r;
  const OverlayLayer layer = makeOverlayLayer(o, data, r);
  ASSERT_EQ(layer.labels, &r.labelIndices);
  ASSERT_EQ(r.labelColours.size(), 2u);  // entry 0 and Precentral_L
  std::size_t region = 0, shown = 0;
  for (std::size_t i = 0; i < data->volume.voxels.size(); ++i) {
    region += data->volume.voxels[i] == 1;
    shown += r.labelIndices.voxels[i] != 0;
    if (r.labelIndices.voxels[i] != 0) ASSERT_EQ(data->volume.voxels[i], 1) << "voxel " << i;
  }
  EXPECT_GT(shown, region / 10);  // the outline of a large region: a shell, not the whole
  EXPECT_LT(shown, region);
  const std::string m = errorOf([&] {
    OverlayResources unused;
    makeOverlayLayer(parseOverlay(std::string(kAal) + ":labels=Precentral"), data, unused);
  });
  EXPECT_NE(m.find("no label named 'Precentral'"), std::string::npos) << m;
  EXPECT_NE(m.find("Precentral_L"), std::string::npos) << m;  // some of the names it has
}

TEST(Overlays, AStudysSceneHoldsItsLayersInOrderAndLoadsEachFileOnce) {
  const std::string dir = test::syntheticDataset(1);
  LoadOptions load;
  load.anatPath = dir + "/anat.nii.gz";
  load.funcPath = dir + "/func.nii.gz";
  const auto study = Study::load(load);
  const std::string labels = writeLabels(test::scratchDir("overlay_study"));
  AppearanceOptions look;
  look.overlays = {parseOverlay(dir + "/anat.nii.gz:cmap=viridis,threshold=900"),
                   parseOverlay(labels + ":labels,blend=add")};
  const auto r = study->makeScene(look, 0);
  ASSERT_EQ(r->scene.overlays.size(), 2u);
  EXPECT_EQ(r->scene.overlays[0].labels, nullptr);
  EXPECT_EQ(r->scene.overlays[0].map.threshold, 900);
  EXPECT_NE(r->scene.overlays[1].labels, nullptr);
  EXPECT_EQ(r->scene.overlays[1].blend, LayerBlend::Add);
  // The label image has no tables beside it: said once, when it is first loaded.
  bool warned = false;
  for (const std::string& w : r->warnings) warned |= w.find("no colour table") != std::string::npos;
  EXPECT_TRUE(warned);
  // The same files again: loaded before, no warnings now, the same data.
  const auto again = study->makeScene(look, 0);
  EXPECT_TRUE(again->warnings.empty());
  EXPECT_EQ(again->overlays[0]->data, r->overlays[0]->data);
  look.overlays.assign(9, look.overlays[0]);
  const std::string m = errorOf([&] { study->makeScene(look, 0); });
  EXPECT_NE(m.find("at most 8 layers"), std::string::npos) << m;
  look.overlays = {parseOverlay(dir + "/missing.nii.gz")};
  const std::string missing = errorOf([&] { study->makeScene(look, 0); });
  EXPECT_NE(missing.find("missing.nii.gz"), std::string::npos) << missing;
  // A run is not an overlay: said, naming the file and the field.
  look.overlays = {parseOverlay(dir + "/func.nii.gz")};
  const std::string run = errorOf([&] { study->makeScene(look, 0); });
  EXPECT_NE(run.find("func.nii.gz: dim[4]"), std::string::npos) << run;
}

}  // namespace
}  // namespace boldray::engine

namespace boldray::engine {
namespace {

TEST(Overlays, ALayersClustersAreTheTableOfTheSameMapGivenAsTheRun) {
  // A z-like map with a positive and a negative blob, as --overlay and as --func (a statistical
  // map): the same clusters, peaks and atlas labels.
  const std::string dir = test::scratchDir("overlay_clusters");
  const Grid grid =
      Grid::make({30, 34, 28}, Mat4::translation({-45, -60, -40}) * Mat4::scale({3, 3, 3}));
  const Volume map = test::makeVolume(grid, [](double i, double j, double k) {
    const auto blob = [&](double ci, double cj, double ck) {
      return std::exp(-((i - ci) * (i - ci) + (j - cj) * (j - cj) + (k - ck) * (k - ck)) / 8);
    };
    return 6 * blob(9, 12, 15) - 5 * blob(20, 20, 10);
  });
  io::NiftiWriteSpec spec;
  spec.dims = {30, 34, 28};
  spec.datatype = io::DataType::Float32;
  spec.worldFromVoxel = grid.worldFromVoxel;
  const std::string path = dir + "/z.nii.gz";
  io::writeNifti(path, spec,
                 test::encodeVoxels(std::vector<double>(map.voxels.begin(), map.voxels.end()),
                                    io::DataType::Float32));
  LoadOptions load;
  load.anatPath = test::syntheticDataset(1) + "/anat.nii.gz";
  AppearanceOptions look;
  look.overlays = {parseOverlay(path + ":threshold=3.1")};
  const auto overlayStudy = Study::load(load);
  const auto layered = overlayStudy->makeScene(look, 0);
  const ClusterTable fromLayer = overlayClusterTable(*overlayStudy, *layered, 1, nullptr);
  load.funcPath = path;
  const auto runStudy = Study::load(load);
  AppearanceOptions runLook;
  runLook.threshold = 3.1;
  const auto run = runStudy->makeScene(runLook, 0);
  const ClusterTable fromRun = clusterTable(*runStudy, *run, 0, nullptr);
  ASSERT_EQ(fromLayer.rows.size(), 2u);
  ASSERT_EQ(fromRun.rows.size(), fromLayer.rows.size());
  for (std::size_t k = 0; k < fromRun.rows.size(); ++k) {
    const Cluster &a = fromLayer.rows[k].cluster, &b = fromRun.rows[k].cluster;
    EXPECT_EQ(a.voxels, b.voxels);
    EXPECT_EQ(a.sign, b.sign);
    EXPECT_NEAR(a.peakValue, b.peakValue, 1e-5);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.peakWorld[c], b.peakWorld[c], 1e-9);
  }
  EXPECT_EQ(fromLayer.statistic, "value");
  std::string m;
  try {
    overlayClusterTable(*overlayStudy, *layered, 2, nullptr);
  } catch (const Error& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("1 overlay layers"), std::string::npos) << m;
}

}  // namespace
}  // namespace boldray::engine
