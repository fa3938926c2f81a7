// The boldray executable end to end: errors users see, info against nibabel, render, synth.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "boldray/io/png.h"
#include "support/test_support.h"

namespace boldray {
namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

TEST(Cli, BadFileGivesOneClearLineAndNonZeroExit) {
  const std::string dir = test::scratchDir("cli_bad");
  test::writeBytes(dir + "/garbage.nii", std::vector<std::uint8_t>(400, 0x41));
  const auto r = test::runBoldray("info " + quoted(dir + "/garbage.nii"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("garbage.nii: sizeof_hdr:"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;

  const auto missing = test::runBoldray("render --anat " + quoted(dir + "/none.nii") + " -o " +
                                        quoted(dir + "/x.png"));
  EXPECT_NE(missing.exitCode, 0);
  EXPECT_NE(missing.output.find("none.nii"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir + "/x.png"));

  const auto noFunc =
      test::runBoldray("render --anat " + quoted(test::nibabelDataDir() + "/anatomical.nii") +
                       " --mode functional -o " + quoted(dir + "/x.png"));
  EXPECT_NE(noFunc.exitCode, 0);
  EXPECT_NE(noFunc.output.find("needs --func"), std::string::npos) << noFunc.output;
}

TEST(Cli, UnknownCommandIsAnErrorNamingTheKnownOnes) {
  for (const char* args : {"nonsense --help", "nonsense", "rendr --anat x.nii -o x.png"}) {
    const auto r = test::runBoldray(args);
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.output.find("unknown command '"), std::string::npos) << r.output;
    for (const char* known : {"info", "render", "synth", "demo", "bench", "view"})
      EXPECT_NE(r.output.find(known), std::string::npos) << known << " in " << r.output;
  }
  EXPECT_EQ(test::runBoldray("--version").exitCode, 0);
}

TEST(Cli, UnknownRendererIsAnErrorNamingTheBackends) {
  const std::string dir = test::scratchDir("cli_renderer");
  const auto r =
      test::runBoldray("render --anat " + quoted(test::nibabelDataDir() + "/anatomical.nii") +
                       " --renderer nonsense -o " + quoted(dir + "/x.png"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("unknown backend 'nonsense' (known: auto, fast, reference"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/x.png"));
  const auto view = test::runBoldray("view --renderer nonsense");
  EXPECT_NE(view.exitCode, 0);
  EXPECT_NE(view.output.find("unknown backend 'nonsense'"), std::string::npos) << view.output;
}

TEST(Cli, BenchSaysWhyALoadFailedInItsChild) {
  // The init figures come from child processes: a child's error must reach the user.
  const std::string dir = test::scratchDir("cli_bench_bad");
  fs::create_directories(dir + "/dataset1");
  fs::copy_file("/usr/share/mricron/templates/ch2bet.nii.gz", dir + "/dataset1/anat.nii.gz");
  test::writeBytes(dir + "/dataset1/func.nii.gz", std::vector<std::uint8_t>(400, 0x41));
  const auto r =
      test::runBoldray("bench --data " + quoted(dir) + " --dataset 1 --runs 1 --frames 1");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("failed in the child"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("func.nii.gz: sizeof_hdr"), std::string::npos) << r.output;
}

TEST(Cli, NoErrorIsABareOutOfMemory) {
  // The fuzzer's 79-byte finding: the error names the file and the field.
  const std::string finding = test::testSourceDir() + "/fuzz/corpus/nifti/vox-offset-3.8e11.nii.gz";
  const std::string dir = test::scratchDir("cli_oom");
  const auto r =
      test::runBoldray("render --anat " + quoted(finding) + " -o " + quoted(dir + "/x.png"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("vox-offset-3.8e11.nii.gz: vox_offset:"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("error: out of memory\n"), std::string::npos) << r.output;
}

TEST(Cli, OverlayOfDifferentSpacesWarnsBeforeRendering) {
  // ch2bet is in MNI space (sform_code 4), nibabel's functional.nii in an aligned scanner space
  // (code 2) somewhere else: both warnings a user needs before trusting an overlay.
  const std::string dir = test::scratchDir("cli_spaces");
  const auto r =
      test::runBoldray("render --anat /usr/share/mricron/templates/ch2bet.nii.gz --func " +
                       quoted(test::nibabelDataDir() + "/functional.nii") + " --size 32x32 -o " +
                       quoted(dir + "/x.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("name different spaces (codes 4 and 2)"), std::string::npos) << r.output;
}

TEST(Cli, InfoJsonMatchesNibabel) {
  const std::string path = test::nibabelDataDir() + "/example4d.nii.gz";
  const auto r = test::runBoldray("info --json " + quoted(path) + " 2>/dev/null");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  const auto oracle = test::nibabelOracle(path);
  EXPECT_EQ(j["dims"], oracle["shape"]);
  EXPECT_EQ(j["datatype"], oracle["datatype"]);
  EXPECT_EQ(j["transform_source"], "sform");
  EXPECT_EQ(j["orientation"], oracle["axcodes"]);
  const auto best = oracle["best_affine"].get<std::vector<std::vector<double>>>();
  for (int row = 0; row < 4; ++row)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(j["world_from_voxel"][row][c].get<double>(), best[row][c], 1e-4);
  ASSERT_TRUE(j["warnings"].is_array());
  EXPECT_EQ(j["pixdim"].size(), 4u);
}

TEST(Cli, RenderWritesAPngOfTheRequestedSize) {
  const std::string dir = test::scratchDir("cli_render");
  const std::string nib = test::nibabelDataDir();
  const auto r = test::runBoldray("render --anat " + quoted(nib + "/anatomical.nii") + " --func " +
                                  quoted(nib + "/functional.nii") +
                                  " --mode combined --size 80x60 -o " + quoted(dir + "/c.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const io::Rgb8Image image = io::readPng(dir + "/c.png");
  EXPECT_EQ(image.width, 80);
  EXPECT_EQ(image.height, 60);
  EXPECT_FALSE(fs::exists(dir + "/c.png.part"));
  const auto bad = test::runBoldray("render --anat " + quoted(nib + "/anatomical.nii") +
                                    " --size 80by60 -o " + quoted(dir + "/d.png"));
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.output.find("--size"), std::string::npos) << bad.output;
}

TEST(Cli, LoadingShowsStageAndPercentOnATerminalOnly) {
  const std::string dir = test::scratchDir("cli_progress");
  const std::string nib = test::nibabelDataDir();
  const std::string args = "render --anat " + quoted(nib + "/anatomical.nii") + " --func " +
                           quoted(nib + "/functional.nii") + " --size 32x32 -o " +
                           quoted(dir + "/p.png");
  // As if the load took longer than the second after which the bar appears.
  const auto shown = test::runBoldrayInTerminal("BOLDRAY_PROGRESS_AFTER_S=0", args);
  ASSERT_EQ(shown.exitCode, 0) << shown.output;
  EXPECT_NE(shown.output.find("loading: reading the"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("100%"), std::string::npos) << shown.output;
  // Not a terminal (a log, a pipe): no bar, however long the load.
  const auto piped = test::runBoldrayWithEnvironment("BOLDRAY_PROGRESS_AFTER_S=0", args);
  ASSERT_EQ(piped.exitCode, 0) << piped.output;
  EXPECT_EQ(piped.output.find("loading:"), std::string::npos) << piped.output;
  // A terminal, and a load quicker than a second: nothing either.
  const auto quick = test::runBoldrayInTerminal("", args);
  ASSERT_EQ(quick.exitCode, 0) << quick.output;
  EXPECT_EQ(quick.output.find("loading:"), std::string::npos) << quick.output;
}

TEST(Cli, SynthIsDeterministicAndReadableByNibabel) {
  const std::string a = test::scratchDir("cli_synth_a"), b = test::scratchDir("cli_synth_b");
  ASSERT_EQ(test::runBoldray("synth --dataset 1 --seed 7 --out " + quoted(a)).exitCode, 0);
  ASSERT_EQ(test::runBoldray("synth --dataset 1 --seed 7 --out " + quoted(b)).exitCode, 0);
  EXPECT_EQ(test::readBytes(a + "/func.nii.gz"), test::readBytes(b + "/func.nii.gz"));
  EXPECT_EQ(test::readBytes(a + "/anat.nii.gz"), test::readBytes(b + "/anat.nii.gz"));
  const auto func = test::nibabelOracle(a + "/func.nii.gz");
  EXPECT_EQ(func["shape"], nlohmann::json({64, 64, 24, 126}));
  EXPECT_EQ(func["datatype"], "int16");
  EXPECT_DOUBLE_EQ(func["zooms"][3].get<double>(), 3.0);
  const auto anat = test::nibabelOracle(a + "/anat.nii.gz");
  EXPECT_EQ(anat["shape"], nlohmann::json({256, 256, 128}));
  EXPECT_EQ(anat["axcodes"], "LAS");
}

TEST(Cli, DemoWritesEveryImage) {
  const std::string dir = test::scratchDir("cli_demo");
  const auto r = test::runBoldray("demo --out " + quoted(dir) +
                                  " --size 48x48 --series-size 24x24 --turntable-frames 4");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* mode : {"structural", "functional", "combined"})
    EXPECT_TRUE(fs::exists(dir + "/images/" + mode + ".png")) << mode;
  // First, a run of real SNR as its model finds it: the map shows the sphere.
  for (const char* model : {"model", "model_block", "model_design"})
    EXPECT_TRUE(fs::exists(dir + "/images/" + model + ".png")) << model;
  EXPECT_NE(r.output.find("model: contrast motor, z > 3.1"), std::string::npos) << r.output;
  const io::Rgb8Image map = io::readPng(dir + "/images/model.png");
  int warm = 0;
  for (std::size_t i = 0; i + 2 < map.rgb.size(); i += 3)
    warm += map.rgb[i] > map.rgb[i + 1] + 40 && map.rgb[i] > map.rgb[i + 2] + 40;
  EXPECT_GT(warm, 3) << "the model's map shows at 48x48";
  auto count = [](const std::string& d) {
    return std::distance(fs::directory_iterator(d), fs::directory_iterator{});
  };
  EXPECT_EQ(count(dir + "/turntable"), 4);
  EXPECT_EQ(count(dir + "/timeseries"), 126);
  EXPECT_NE(r.output.find("took"), std::string::npos);
}

}  // namespace
}  // namespace boldray

namespace boldray {
namespace {

TEST(Cli, GpuRendererDrawsTheFastPictureAndSaysWhichContextItUses) {
  const std::string dir = test::scratchDir("cli_gpu");
  const std::string data = test::syntheticDataset(1);
  const auto info = test::runBoldray("info --gpu");
  ASSERT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(info.output.find("gpu renderer:"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("gpu version:  4."), std::string::npos) << info.output;
  io::Rgb8Image pictures[2];
  int i = 0;
  for (const char* renderer : {"fast", "gpu"}) {
    const std::string png = dir + "/" + renderer + ".png";
    const auto r = test::runBoldray("render --anat " + quoted(data + "/anat.nii.gz") + " --func " +
                                    quoted(data + "/func.nii.gz") + " --size 64x48 --renderer " +
                                    renderer + " -o " + quoted(png));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find(std::string("(") + renderer + " renderer)"), std::string::npos)
        << r.output;
    pictures[i++] = io::readPng(png);
  }
  ASSERT_EQ(pictures[0].rgb.size(), pictures[1].rgb.size());
  int worst = 0, lit = 0;
  for (std::size_t k = 0; k < pictures[0].rgb.size(); ++k) {
    worst = std::max(worst, std::abs(int(pictures[0].rgb[k]) - int(pictures[1].rgb[k])));
    lit += pictures[0].rgb[k] > 30;
  }
  EXPECT_LE(worst, 2);
  EXPECT_GT(lit, 500) << "the comparison needs a picture";
  // The bench on the GPU: every condition of the paper's tables that applies to it.
  const std::string jsonPath = dir + "/bench.json";
  // With init: its children are forked before this process makes a GL context (a driver's
  // threads do not survive a fork).
  const auto b = test::runBoldray("bench --renderer gpu --data " + quoted(dir) +
                                  "/bench --dataset 1 --runs 1 --frames 1 --size 32x24 --json > " +
                                  quoted(jsonPath) + " 2>/dev/null && cat " + quoted(jsonPath));
  ASSERT_EQ(b.exitCode, 0) << b.output;
  const auto j = nlohmann::json::parse(b.output);
  EXPECT_EQ(j["renderer"], "gpu");
  EXPECT_GT(j["dataset1"]["init_s"]["all_first_frame"].get<double>(), 0) << j.dump();
  const auto& conditions = j["dataset1"]["conditions"];
  EXPECT_EQ(conditions.size(),
            25u);  // 5 columns × (on demand, preload, step 2, difference, rotating)
  for (const auto& c : conditions) {
    EXPECT_GT(c["fps"].get<double>(), 0) << c.dump();
    EXPECT_GT(c["gpu_texture_mb"].get<double>(), 0) << c.dump();
  }
}

TEST(Cli, GpuRendererWithoutAnOpenGLContextIsAClearError) {
  // No EGL driver at all (glvnd pointed at none): a clear error, no picture, no crash.
  const std::string dir = test::scratchDir("cli_no_gpu");
  const std::string data = test::syntheticDataset(1);
  const auto r = test::runBoldrayWithEnvironment("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json",
                                                 "render --anat " + quoted(data + "/anat.nii.gz") +
                                                     " --renderer gpu --size 32x32 -o " +
                                                     quoted(dir + "/none.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("--renderer gpu: no OpenGL context can be made here"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/none.png"));
  const auto info = test::runBoldrayWithEnvironment(
      "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json", "info --gpu");
  EXPECT_EQ(info.exitCode, 1) << info.output;
}

TEST(Cli, BenchMeasuresEveryConditionOfThePaperTables) {
  // A tiny run of the real command: every table cell present and measured, the per-sample
  // activity taking the same samples as the per-frame difference (only their cost differs).
  const std::string dir = test::scratchDir("cli_bench");
  // Progress goes to stderr, which the test runner merges into the output: read stdout back
  // from a file.
  const std::string jsonPath = dir + "/bench.json", mdPath = dir + "/bench.md";
  const auto r = test::runBoldray("bench --data " + quoted(dir) +
                                  " --dataset 1 --runs 1 --frames 2 --size 48x32 --json > " +
                                  quoted(jsonPath) + " 2>/dev/null && cat " + quoted(jsonPath));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  const auto& conditions = j["dataset1"]["conditions"];
  // 5 columns × (on demand, preload, step 2, difference volumes, rotating) + 4 per-sample
  // + 2 incremental (the playback columns).
  ASSERT_EQ(conditions.size(), 31u);
  std::map<std::string, double> defaultSamples;
  for (const auto& c : conditions) {
    EXPECT_GT(c["fps"].get<double>(), 0) << c.dump();
    EXPECT_GT(c["samples_per_frame"].get<double>(), 0) << c.dump();
    if (c["storage"] == "preload" && c["step"] == 1.0 && !c["rotating"].get<bool>() &&
        !c["difference_volumes"].get<bool>() && !c["activity_per_sample"].get<bool>() &&
        !c["incremental"].get<bool>())
      defaultSamples[c["column"].get<std::string>()] = c["samples_per_frame"].get<double>();
  }
  int perSample = 0;
  for (const auto& c : conditions)
    if (c["activity_per_sample"].get<bool>()) {
      ++perSample;
      const double expected = defaultSamples.at(c["column"].get<std::string>());
      EXPECT_NEAR(c["samples_per_frame"].get<double>(), expected, 1e-3 * expected) << c.dump();
    }
  EXPECT_EQ(perSample, 4);
  int incremental = 0;
  for (const auto& c : conditions)
    if (c["incremental"].get<bool>()) {  // a subset of the tiles: never more samples
      ++incremental;
      EXPECT_LE(c["samples_per_frame"].get<double>(),
                defaultSamples.at(c["column"].get<std::string>()))
          << c.dump();
    }
  EXPECT_EQ(incremental, 2);
  EXPECT_GT(j["dataset1"]["init_s"]["all"].get<double>(), 0);
  EXPECT_GT(j["dataset1"]["init_s"]["gzip_dc"].get<double>(), 0);
  // Memory: the anatomy is held once. The fast renderer samples the bricks loaded (int16, 24 MB
  // for dataset 1's 256×256×128 voxels), so drawing the first frame adds no copy of them.
  const auto& memory = j["dataset1"]["peak_memory_mb"];
  EXPECT_GT(memory["single"].get<double>(), 24);
  EXPECT_LT(memory["all_first_frame"].get<double>(), memory["all"].get<double>() + 10);
  EXPECT_GT(j["dataset1"]["init_s"]["all_first_frame"].get<double>(),
            j["dataset1"]["init_s"]["all"].get<double>());
  // The markdown table: unmeasured cells print "-", never a number.
  const auto md =
      test::runBoldray("bench --data " + quoted(dir) +
                       " --dataset 1 --runs 1 --frames 1 --size 16x16 --frames-only > " +
                       quoted(mdPath) + " 2>/dev/null && cat " + quoted(mdPath));
  ASSERT_EQ(md.exitCode, 0) << md.output;
  EXPECT_NE(md.output.find("| preload, activity per sample, step 1 | - |"), std::string::npos)
      << md.output;
}

}  // namespace
}  // namespace boldray
