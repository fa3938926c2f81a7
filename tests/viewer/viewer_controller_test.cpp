// The viewer's controller without a window: the script's verbs (one table) change the state the
// window draws, playback steps and loops, picking finds the anatomy, and a failing line stops the
// script. The window's own actions (screenshots, movies, the renderer) are recorded by a window
// that loads synchronously; tests/viewer/viewer_test.py runs the same verbs in a real window.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "boldray/engine/synth.h"
#include "boldray/frontend/command_line.h"
#include "controller.h"
#include "support/test_support.h"

namespace boldray::viewer {
namespace {

/// A window with no screen: loads at once, is always settled, and writes down what it was
/// asked to do.
class RecordingWindow final : public ViewerWindow {
 public:
  ViewerController* controller = nullptr;
  std::vector<std::string> calls;

  void loadFile(const std::string& path, int role) override {
    engine::LoadOptions load =
        controller->session ? controller->session->load : engine::LoadOptions{};
    (role == 2 ? load.funcPath : load.anatPath) = path;
    controller->adopt(loadSession(load));
  }
  void dropFiles(const std::vector<std::string>& paths) override {
    calls.push_back("drop " + std::to_string(paths.size()));
  }
  bool loading() const override { return false; }
  bool settled() const override { return true; }
  ViewSize viewSize() const override { return {320, 240, 240}; }
  void setRenderer(const std::string& name) override { calls.push_back("renderer " + name); }
  void clickSlice(SliceAxis axis, double, double) override {
    calls.push_back("slice " + std::to_string(static_cast<int>(axis)));
  }
  void captureWindow(const std::string& path) override { calls.push_back("screenshot " + path); }
  void saveView(const std::string& path) override { calls.push_back("save-view " + path); }
  void saveFigure(const std::string& path, const std::string& layout) override {
    calls.push_back("save-figure " + path + " " + layout);
  }
  void exportMovie(const std::string& path, bool turntable, std::optional<int> count) override {
    calls.push_back("movie " + path + (turntable ? " turntable " : " time ") +
                    std::to_string(count.value_or(-1)));
  }
  void writeState(const std::string& path) override { calls.push_back("state " + path); }
  void setAtlas(const std::string& name) override { calls.push_back("atlas " + name); }
  void goToCluster(std::size_t row) override { calls.push_back("cluster " + std::to_string(row)); }
};

struct Fixture {
  RecordingWindow window;
  ViewerController controller{window};
  Fixture() { window.controller = &controller; }

  /// Runs `lines` as a script file, line by line, until it asks to quit.
  void runScript(const std::string& lines) {
    const std::string path = test::scratchDir("viewer_controller") + "/script.txt";
    std::ofstream(path) << lines;
    controller.setScript(parseScript(path));
    for (int step = 0; step < 1000 && !controller.quit; ++step) controller.stepScript(Clock::now());
  }
};

std::string dataset(const char* file) {
  return test::syntheticDataset(1) + "/" + file;
}

TEST(ViewerController, EveryVerbOfTheTableIsCheckedByTheParserAndRuns) {
  const auto& verbs = scriptVerbs();
  ASSERT_GE(verbs.size(), 30u);
  for (const ScriptVerb& v : verbs) {
    EXPECT_LE(v.fewest, v.most) << v.name;
    EXPECT_EQ(std::string(v.usage).rfind(v.name, 0), 0u) << v.name << ": usage starts with it";
    EXPECT_NE(v.run, nullptr) << v.name;
    EXPECT_EQ(findScriptVerb(v.name), &v);
  }
  const std::string path = test::scratchDir("viewer_verbs") + "/script.txt";
  std::ofstream(path) << "mode functional\n\ntime 1 2\n";
  try {
    parseScript(path);
    FAIL() << "a verb with too many arguments was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(":3: 'time' takes 1 arguments"), std::string::npos)
        << e.what();
  }
}

TEST(ViewerController, AScriptChangesWhatTheWindowDraws) {
  Fixture f;
  f.runScript("load-anat " + dataset("anat.nii.gz") + "\nload-func " + dataset("func.nii.gz") +
              "\nmode functional\ntime 3.25\nthreshold 0.3\ndrag 40 0\nwheel 2\nclip 90 0 5\n"
              "mip on\ntransparent on 0.25\nstep 0.5\nspeed max\nplay\nrenderer reference\n"
              "screenshot a.png\nmovie m.mp4 time 3\nclick-slice coronal 0.5 0.5\n"
              "atlas aal\ncluster 2\nstate s.json\nquit\nmode structural\n");
  ViewerController& c = f.controller;
  EXPECT_EQ(c.exitStatus, 0);
  ASSERT_TRUE(c.session && c.session->hasFunctional());
  EXPECT_EQ(c.settings.mode, RenderMode::Functional);  // the line after quit did not run
  EXPECT_EQ(c.settings.time, 3);
  EXPECT_DOUBLE_EQ(c.settings.timeFraction, 0.25);
  EXPECT_DOUBLE_EQ(c.settings.threshold, 0.3);
  EXPECT_NE(c.camera.azimuthDeg, CameraControl{}.azimuthDeg);
  EXPECT_NEAR(c.camera.zoom, 1.1 * 1.1, 1e-12);
  EXPECT_TRUE(c.settings.clipPlanes[0].enabled);
  EXPECT_DOUBLE_EQ(c.settings.clipPlanes[0].offsetMm, 5);
  EXPECT_FALSE(c.settings.clipPlanes[1].enabled);
  EXPECT_TRUE(c.settings.maximumProjection);
  EXPECT_TRUE(c.settings.transparentThreshold);
  EXPECT_DOUBLE_EQ(c.settings.transparentFloor, 0.25);
  EXPECT_DOUBLE_EQ(c.settings.stepVoxels, 0.5);
  EXPECT_TRUE(c.playback.playing);
  EXPECT_EQ(c.playback.speedIndex, 4);
  EXPECT_EQ(f.window.calls, (std::vector<std::string>{"renderer reference", "screenshot a.png",
                                                      "movie m.mp4 time 3", "slice 1", "atlas aal",
                                                      "cluster 1", "state s.json"}));
}

TEST(ViewerController, FiguresAndScenesOfTheView) {
  Fixture f;
  const std::string scene = test::scratchDir("viewer-scene") + "/view.json";
  f.runScript("load-anat " + dataset("anat.nii.gz") + "\nload-func " + dataset("func.nii.gz") +
              "\nthreshold 0.3\nsave-figure f.svg four\nsave-figure g.png\nsave-scene " + scene +
              "\nquit\n");
  EXPECT_EQ(f.controller.exitStatus, 0);
  EXPECT_EQ(f.window.calls,
            (std::vector<std::string>{"save-figure f.svg four", "save-figure g.png "}));
  const auto saved = nlohmann::json::parse(std::ifstream(scene));
  EXPECT_EQ(saved["boldray"], "scene");
  EXPECT_EQ(saved["options"]["threshold"], "0.3");
  EXPECT_FALSE(saved["options"].contains("anat"));
}

TEST(ViewerController, AScenesPictureOptionsBecomeTheViewAndComeBackTheSame) {
  Fixture f;
  f.runScript("load-anat " + dataset("anat.nii.gz") + "\nload-func " + dataset("func.nii.gz") +
              "\nquit\n");
  ViewerController& c = f.controller;
  ASSERT_TRUE(c.session);
  const std::vector<std::string> words = {"--threshold", "0.3",         "--neg-threshold",
                                          "0.4",         "--func-cmap", "viridis",
                                          "--cmap",      "bone",        "--opacity",
                                          "0.1",         "--sign",      "positive",
                                          "--shading",   "--azimuth",   "30",
                                          "--elevation", "10",          "--zoom",
                                          "1.5",         "--pan",       "4,-2",
                                          "--clip",      "1,0,0,5",     "--step",
                                          "0.5",         "--mode",      "functional",
                                          "--time",      "3.25"};
  const frontend::PictureOptions o = frontend::parsePictureWords(words);
  applyPictureOptions(*c.session, o, c.colormaps(), c.settings, c.camera);
  EXPECT_DOUBLE_EQ(c.settings.threshold, 0.3);
  EXPECT_EQ(c.colormaps()[static_cast<std::size_t>(c.settings.functionalColormap)].name(),
            "viridis");
  EXPECT_TRUE(c.settings.shading);
  EXPECT_FALSE(c.settings.showNegative);
  EXPECT_DOUBLE_EQ(c.camera.azimuthDeg, 30);
  EXPECT_EQ(c.settings.mode, RenderMode::Functional);
  EXPECT_EQ(c.settings.time, 3);
  // The view's own options back: the scene's, clip plane included.
  const frontend::PictureOptions back =
      pictureOptions(*c.session, c.settings, c.camera, c.colormaps(), 512, 512);
  for (const std::string& w :
       {"--threshold", "--func-cmap", "--cmap", "--opacity", "--sign", "--shading", "--azimuth",
        "--elevation", "--zoom", "--pan", "--step", "--mode", "--time", "--neg-threshold"}) {
    const auto given = std::find(words.begin(), words.end(), w);
    const std::vector<std::string> written = frontend::optionsToWords(back);
    const auto found = std::find(written.begin(), written.end(), w);
    ASSERT_NE(found, written.end()) << w;
    if (w != "--shading") EXPECT_EQ(*(found + 1), *(given + 1)) << w;
  }
  ASSERT_EQ(back.view.clipPlanes.size(), 1u);
  EXPECT_NEAR(back.view.clipPlanes[0][0], 1, 1e-9);
  EXPECT_NEAR(back.view.clipPlanes[0][1], 0, 1e-9);
  EXPECT_NEAR(back.view.clipPlanes[0][3], 5, 1e-9);
}

TEST(ViewerController, TimeIsClampedToTheRunAndModesNeedOne) {
  Fixture f;
  ViewerController& c = f.controller;
  f.window.loadFile(dataset("anat.nii.gz"), 1);
  const RenderMode before = c.settings.mode;
  c.setMode(RenderMode::Functional);
  EXPECT_EQ(c.settings.mode, before);
  EXPECT_NE(c.settings.mode, RenderMode::Functional);
  EXPECT_NE(c.status.find("need a functional run"), std::string::npos) << c.status;
  f.window.loadFile(dataset("func.nii.gz"), 2);
  const std::int64_t last = c.session->timePoints() - 1;
  c.setTime(1e6);
  EXPECT_EQ(c.settings.time, last);
  EXPECT_EQ(c.settings.timeFraction, 0);  // nothing after the last time point to blend with
  c.setTime(-3.5);
  EXPECT_EQ(c.settings.time, 0);
  EXPECT_EQ(c.settings.timeFraction, 0);
}

TEST(ViewerController, PlaybackStepsWhenTheFrameIsShownAndLoops) {
  Fixture f;
  ViewerController& c = f.controller;
  f.window.loadFile(dataset("anat.nii.gz"), 1);
  f.window.loadFile(dataset("func.nii.gz"), 2);
  const std::int64_t n = c.session->timePoints();
  c.playback.speedIndex = 4;  // as fast as frames come
  c.playback.playing = true;
  c.setTime(double(n - 1));
  const auto now = Clock::now();
  EXPECT_FALSE(c.advancePlayback(now, false));  // the last frame is not on screen yet
  EXPECT_EQ(c.settings.time, n - 1);
  EXPECT_TRUE(c.advancePlayback(now, true));
  EXPECT_EQ(c.settings.time, 0);  // looped
  c.playback.loop = false;
  c.setTime(double(n - 1));
  EXPECT_FALSE(c.advancePlayback(now, true));
  EXPECT_FALSE(c.playback.playing);

  // At real time: a step once a TR has passed, and with interpolation a fraction of one.
  const double tr = c.session->data().functional->repetitionTimeSeconds();
  ASSERT_GT(tr, 0);
  c.playback = {};
  c.playback.playing = true;
  c.playback.lastStep = now;
  c.setTime(0);
  const auto later =
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tr * 1.01));
  EXPECT_FALSE(c.advancePlayback(now, true));
  EXPECT_TRUE(c.advancePlayback(later, false));
  EXPECT_EQ(c.settings.time, 1);
  c.playback.interpolate = true;
  c.playback.lastStep = now;
  EXPECT_TRUE(c.advancePlayback(
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tr * 0.5)),
      false));
  EXPECT_EQ(c.settings.time, 1);
  EXPECT_NEAR(c.settings.timeFraction, 0.5, 1e-6);
}

TEST(ViewerController, ClickingTheViewPicksTheAnatomyAndTheEdgeNothing) {
  Fixture f;
  ViewerController& c = f.controller;
  f.window.loadFile(dataset("anat.nii.gz"), 1);
  c.setMode(RenderMode::Structural);
  c.crosshairWorld = {1000, 1000, 1000};
  c.pick(0.5, 0.5);
  const Grid& anatomy = c.session->data().anatomy.grid;
  const Vec3 voxel = anatomy.voxelFromWorld.transformPoint(c.crosshairWorld);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(voxel[a], -0.5) << a;
    EXPECT_LE(voxel[a], double(anatomy.dims[a]) - 0.5) << a;
  }
  const Vec3 picked = c.crosshairWorld;
  c.pick(0.001, 0.001);  // the corner: background
  EXPECT_EQ(c.crosshairWorld, picked);
  EXPECT_EQ(c.status, "nothing visible under the cursor");
}

TEST(ViewerController, AFailingLineStopsTheScriptWithStatusOne) {
  Fixture f;
  f.runScript("time 3\nmode combined\n");  // nothing is loaded: `time` fails
  EXPECT_TRUE(f.controller.quit);
  EXPECT_EQ(f.controller.exitStatus, 1);
  Fixture g;
  g.runScript("load " + dataset("anat.nii.gz") + "\nmode sideways\n");
  EXPECT_EQ(g.controller.exitStatus, 1);
  ASSERT_TRUE(g.controller.session);
}

TEST(ViewerController, AModelShowsItsMapUntilATimePointIsChosen) {
  const engine::LoadOptions load = test::realisticModelLoad();
  Fixture f;
  ViewerController& c = f.controller;
  c.adopt(loadSession(load));
  ASSERT_TRUE(c.session && c.session->study->model());
  EXPECT_TRUE(c.settings.modelMap);  // as `render --glm` shows it
  EXPECT_EQ(shownTimePoint(c.settings), std::int64_t(engine::kModelMapTime));
  const std::string map =
      renderCommandLine(*c.session, c.settings, c.camera, c.colormaps(), 64, 64);
  EXPECT_NE(map.find("--glm"), std::string::npos) << map;
  EXPECT_EQ(map.find("--time"), std::string::npos) << map;
  c.setTime(16);
  EXPECT_FALSE(c.settings.modelMap);
  EXPECT_NE(
      renderCommandLine(*c.session, c.settings, c.camera, c.colormaps(), 64, 64).find("--time 16"),
      std::string::npos);
  // The model panel's verbs: what shows of the fit changes (the map again), and the copied
  // command says so; the render worker redraws it (Engine.AModelShownAnotherWay…).
  f.runScript("model-contrast 2*motor\nmodel-threshold fdr 0.01\nmodel-extent 7\n");
  EXPECT_EQ(c.exitStatus, 0);
  EXPECT_TRUE(c.settings.modelMap);
  EXPECT_EQ(c.settings.modelShown,
            (engine::ModelShown{"2*motor", {model::HeightControl::Fdr, 0.01}, 7}));
  const std::string shown =
      renderCommandLine(*c.session, c.settings, c.camera, c.colormaps(), 64, 64);
  for (const char* words : {"--contrast '2*motor'", "--fdr 0.01", "--cluster-size 7"})
    EXPECT_NE(shown.find(words), std::string::npos) << words << " in " << shown;
  // A contrast over an unknown regressor, or a q of 2, fails its line and changes nothing.
  for (const char* line : {"model-contrast grip\n", "model-threshold fdr 2\n"}) {
    c.exitStatus = 0;
    c.quit = false;
    f.runScript(line);
    EXPECT_EQ(c.exitStatus, 1) << line;
    EXPECT_EQ(c.settings.modelShown.contrast, "2*motor") << line;
    EXPECT_EQ(c.settings.modelShown.height.value, 0.01) << line;
  }
}

TEST(ViewerController, TheLayerListAddsShowsMovesAndRemovesLayersAndTheCommandCarriesThem) {
  Fixture f;
  const std::string anat = dataset("anat.nii.gz");
  f.runScript("load-anat " + anat + "\nload-func " + dataset("func.nii.gz") + "\nlayer-add " +
              anat + ":cmap=viridis,threshold=150\nlayer-add " + anat +
              ":threshold=100,blend=add\nlayer-move 2 down\nlayer-show 1 off\n"
              "layer-keys 2 cmap=winter,threshold=120\nshow-through 30\n");
  ASSERT_TRUE(f.controller.status.find("failed") == std::string::npos) << f.controller.status;
  const std::vector<ViewLayer>& layers = f.controller.settings.layers;
  ASSERT_EQ(layers.size(), 2u);
  EXPECT_EQ(layers[0].options.blend, LayerBlend::Add);  // moved down to the bottom
  EXPECT_FALSE(layers[0].visible);
  EXPECT_EQ(layers[1].options.colormap, "winter");
  EXPECT_EQ(layers[1].options.threshold, 120);
  EXPECT_EQ(f.controller.settings.showThroughMm, 30);
  // The copied command carries the shown layers (the hidden one not) and show-through.
  const std::string line =
      renderCommandLine(*f.controller.session, f.controller.settings, f.controller.camera,
                        f.controller.colormaps(), 320, 240);
  EXPECT_NE(line.find("--overlay " + anat + ":cmap=winter,threshold=120"), std::string::npos)
      << line;
  EXPECT_EQ(line.find("blend=add"), std::string::npos) << line;
  EXPECT_NE(line.find("--show-through 30"), std::string::npos) << line;
  // A bad key or file changes nothing and says why; the layers stay over a new study.
  EXPECT_THROW(f.controller.addLayer(anat + ":cmap=nonsense"), Error);
  EXPECT_THROW(f.controller.addLayer("missing.nii.gz"), Error);
  EXPECT_EQ(f.controller.settings.layers.size(), 2u);
  f.window.loadFile(dataset("func.nii.gz"), 2);
  f.controller.removeLayer(0);
  ASSERT_EQ(f.controller.settings.layers.size(), 1u);
  EXPECT_EQ(f.controller.settings.layers[0].options.colormap, "winter");
  EXPECT_THROW(f.controller.removeLayer(3), Error);
}

TEST(Slices, LayersAreDrawnOverTheSliceWhereTheyShow) {
  Fixture f;
  f.window.loadFile(dataset("anat.nii.gz"), 1);
  f.window.loadFile(dataset("func.nii.gz"), 2);
  const Session& session = *f.controller.session;
  const ViewSettings& s = f.controller.settings;
  const SlicePlane plane =
      slicePlane(session.data().anatomy.grid, SliceAxis::Axial, f.controller.crosshairWorld, false);
  const SliceLayers layers = sliceLayers(session, s, f.controller.colormaps(), plane);
  // A map over the anatomy's bright half: viridis where it shows, the slice elsewhere.
  const engine::OverlayOptions o =
      engine::parseOverlay(dataset("anat.nii.gz") + ":cmap=viridis,threshold=150");
  Warnings unused;
  engine::OverlayResources held;
  const OverlayLayer layer =
      engine::makeOverlayLayer(o, session.study->overlayData(o, unused), held);
  const std::vector<std::uint8_t> bare =
      compositeSlice(layers, session, s, f.controller.colormaps());
  const std::vector<std::uint8_t> with =
      compositeSlice(layers, session, s, f.controller.colormaps(), {}, {layer});
  std::size_t shown = 0, same = 0;
  for (int y = 0; y < plane.height; ++y)
    for (int x = 0; x < plane.width; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * plane.width + x) * 4;
      const ActivityColour c = classifyOverlay(layer, worldAtPixel(plane, x, y));
      if (c.alpha > 0) {
        ++shown;
        ASSERT_NEAR(with[i], 255 * c.colour.r, 1.0) << x << "," << y;
        ASSERT_NEAR(with[i + 1], 255 * c.colour.g, 1.0);
      } else {
        same += with[i] == bare[i] && with[i + 1] == bare[i + 1] && with[i + 2] == bare[i + 2];
      }
    }
  EXPECT_GT(shown, 500u);
  EXPECT_EQ(same, std::size_t(plane.width) * plane.height - shown);
}

}  // namespace
}  // namespace boldray::viewer
