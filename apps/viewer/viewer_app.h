#pragma once
// The viewer's window and its loop, over the window-free ViewerController (controller.h) that
// holds the state and runs the script. viewer_app.cpp holds the loop, input and the actions the
// controller asks of the window; panel.cpp draws the controls, slices and time course.

#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <imgui.h>
#include "boldray/engine/clusters.h"
#include "controller.h"
#include "file_browser.h"
#include "render_worker.h"
#include "script.h"
#include "slices.h"
#include "viewer.h"

struct GLFWwindow;

namespace boldray::viewer {

/// A GL texture holding an RGB or RGBA8 image.
struct Texture {
  unsigned id = 0;
  int width = 0, height = 0;
  void upload(const std::uint8_t* pixels, int w, int h, bool rgba);
  void release();
};

/// The image rectangle of a view, in ImGui (window) coordinates.
struct ViewRect {
  float x = 0, y = 0, w = 1, h = 1;
};

class ViewerApp final : public ViewerWindow {
 public:
  /// `window`'s context must be current; with OpenGL 4.5 core the GPU backend can be chosen.
  ViewerApp(GLFWwindow* window, const ViewerOptions& options);
  ~ViewerApp() override;
  /// Runs until the window closes or the script quits; returns the exit status.
  int run();
  /// Files dropped on the window (GLFW callback).
  void onDrop(int count, const char** paths);

 private:
  // ViewerWindow: what the controller (and its script) asks of the window.
  void loadFile(const std::string& path, int role) override;
  void dropFiles(const std::vector<std::string>& paths) override;
  bool loading() const override { return loading_ != nullptr; }
  bool settled() const override;
  ViewSize viewSize() const override;
  void setRenderer(const std::string& name) override;
  void clickSlice(SliceAxis axis, double fx, double fy) override;
  void captureWindow(const std::string& path) override;
  void saveView(const std::string& path) override;
  void saveFigure(const std::string& path, const std::string& layout) override;
  void exportMovie(const std::string& path, bool turntable, std::optional<int> count) override;
  void writeState(const std::string& path) override;
  void setAtlas(const std::string& nameOrFile) override;
  void goToCluster(std::size_t row) override;

  // viewer_app.cpp
  void startLoad(engine::LoadOptions options);
  void pollLoad();
  /// A live run's newest volumes into the study, when the render worker is not drawing it.
  void pollLive();
  void drawLiveSection();
  void adopt(std::shared_ptr<Session> session);
  void requestRender();
  void pollRenderWorker();
  double nextWakeSeconds() const;
  void handleKeys();
  void handleViewInput(const ViewRect& rect);
  /// The visible surface under a point of the 3D view (as a click picks it), if any.
  std::optional<Vec3> surfaceAt(const ViewRect& rect, double mouseX, double mouseY) const;
  void startMovie();                // the panel's movie settings
  RenderRequest fullViewRequest();  // the view at full size, with a new serial
  void drawMovieControls();
  std::string commandLine() const;
  std::pair<int, int> viewPixels() const;

  // panel.cpp
  void drawFrame();
  void draw3DView();
  void drawSlices();
  void drawPanel();
  void drawFileSection();
  void drawTimeSection();
  void drawAppearanceSections();
  // panel_activity.cpp
  void drawActivationSection();
  void drawActivitySection();
  void drawClipSection();
  void drawCrosshairSection();
  void drawTimeCourse();
  void updateSlices();
  // panel_model.cpp
  void drawModelSection();
  // panel_layers.cpp
  void drawLayerSection();
  // panel_clusters.cpp
  void drawClusterSection();
  void updateClusterTable();
  void sortClusterRows();
  void setAtlas(const std::string& nameOrFile, const std::string& labelsPath);
  /// The atlas's region name at `world` ("" without an atlas or outside every region).
  std::string atlasLabelAt(Vec3 world) const;
  /// The table's state for tests: count, selection and the first rows.
  nlohmann::json clusterState() const;

  GLFWwindow* window_;
  /// The GPU backend's render-thread context: a hidden window sharing `window_`'s textures,
  /// made when the GPU is first chosen.
  GLFWwindow* renderContext_ = nullptr;
  bool gpuAvailable_ = false;  ///< `window_`'s context is OpenGL 4.5 core or later
  ViewerOptions options_;
  ViewerController controller_;
  std::unique_ptr<BackgroundLoad> loading_;
  std::string error_;
  std::string modelContrastText_, modelError_;  ///< the model section's contrast field and error
  char layerText_[512] = {};                    ///< the layer section's file field
  // The shown layers as the slices draw them (their data owned here), and the list's text.
  std::vector<std::unique_ptr<engine::OverlayResources>> sliceOverlayData_;
  std::vector<OverlayLayer> sliceOverlays_;
  std::string sliceLayersKey_;
  std::string layerError_;  ///< and what its last change said
  std::vector<std::string> warnings_;
  std::vector<std::string> dropped_;

  std::unique_ptr<RenderWorker> worker_;
  std::uint64_t serial_ = 0;
  std::optional<RenderRequest> submitted_;  // the newest request sent
  std::optional<RenderRequest> shown_;      // the request whose frame is on screen
  Texture viewTexture_;
  unsigned gpuTexture_ = 0;  ///< the GPU frame shown instead (owned by the render thread)
  ViewRect viewRect_;
  double interactiveScale_ = 0.5;
  int targetFps_ = 30;  ///< while interacting, reduced frames aim at this rate
  double lastRenderMs_ = 0;
  std::deque<Clock::time_point> shownTimes_;  // for the 3D fps readout
  bool dragging_[3] = {false, false, false};
  double dragTravel_ = 0;

  engine::LoadOptions pendingLoad_;  // the Activity section's choices, applied by reloading
  char eventsPath_[512] = "";

  std::array<Texture, 3> sliceTextures_;
  std::array<SlicePlane, 3> slicePlanes_;
  std::array<SliceLayers, 3> sliceLayers_;
  std::string sliceAnatomyKey_, sliceOverlayKey_;  // what the slice textures show
  engine::TimeCourse timeCourse_;
  std::int64_t timeCourseIndex_ = -2;
  const Session* timeCourseSession_ = nullptr;
  const engine::ClusteredActivity* timeCourseClusters_ = nullptr;

  std::shared_ptr<const LabelAtlas> atlas_;
  std::string atlasName_;  ///< what the atlas was chosen as ("" for none)
  std::shared_ptr<const engine::ClusterTable> clusterTable_;
  std::string clusterKey_;                 ///< what `clusterTable_` was made for
  double clusterMs_ = 0;                   ///< how long it took
  std::vector<std::size_t> clusterOrder_;  ///< rows in the table's sort order
  int clusterSortColumn_ = 2;
  bool clusterSortAscending_ = false;
  std::ptrdiff_t selectedCluster_ = -1;  ///< row of the table, −1: none
  ImVec2 hoverMouse_{-1, -1};            ///< where the 3D view's hover label was looked up
  std::string hoverLabel_;

  FileBrowser browser_;
  int browserRole_ = 0;
  int baselineVolumes_ = 1;
  char screenshotPath_[512] = "boldray_view.png";
  char figurePath_[512] = "boldray_figure.png";  ///< .svg or .pdf: vector furniture
  int figureLayout_ = 0;                         ///< into the panel's layouts (0: this view)
  char scenePath_[512] = "boldray_scene.json";
  std::shared_ptr<MovieJob> movieJob_;  // the export running or last run
  char moviePath_[512] = "boldray_movie.mp4";
  int movieKind_ = 0, movieFrames_ = 72, movieFramesPerVolume_ = 1;
  float movieFps_ = 24;
  std::string copiedCommand_;
};

}  // namespace boldray::viewer
