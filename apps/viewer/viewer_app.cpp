#include "viewer_app.h"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "boldray/engine/backends.h"
#include "boldray/engine/synth.h"
#include "boldray/io/file_bytes.h"
#include "live_feed.h"

namespace boldray::viewer {
namespace {

bool sameRequest(const RenderRequest& a, const RenderRequest& b) {
  return a.session == b.session && a.settings == b.settings && a.width == b.width &&
         a.height == b.height && a.camera == b.camera && a.studyVersion == b.studyVersion;
}

}  // namespace

void Texture::upload(const std::uint8_t* pixels, int w, int h, bool rgba) {
  if (!id) {
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  glBindTexture(GL_TEXTURE_2D, id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, rgba ? GL_RGBA8 : GL_RGB8, w, h, 0, rgba ? GL_RGBA : GL_RGB,
               GL_UNSIGNED_BYTE, pixels);
  width = w;
  height = h;
}

void Texture::release() {
  if (id) glDeleteTextures(1, &id);
  id = 0;
}

ViewerApp::ViewerApp(GLFWwindow* window, const ViewerOptions& options)
    : window_(window), options_(options), controller_(*this) {
  gpuAvailable_ = glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MAJOR) * 10 +
                      glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MINOR) >=
                  45;  // as runViewer checks before choosing the GPU for auto
  setRenderer(options.renderer);
  if (!options.script.empty()) controller_.setScript(parseScript(options.script));
  if (!options.atlas.empty()) setAtlas(options.atlas, options.atlasLabels);
  engine::LoadOptions load = options.load;
  if (!options.follow.dir.empty()) {  // a live run: its anatomy, then its first volume
    loading_ = std::make_unique<BackgroundLoad>(load, options.follow);
    return;
  }
  if (load.anatPath.empty()) {  // the default data, made on first use as `demo` does
    const std::string dir = options.defaultData + "/data/dataset1";
    load.anatPath = dir + "/anat.nii.gz";
    load.funcPath = dir + "/func.nii.gz";
    if (!io::fileExists(load.anatPath) || !io::fileExists(load.funcPath)) {
      std::fprintf(stderr, "making the default data (synth --dataset 1) ...\n");
      Warnings warnings;
      engine::synthesizeDataset(1, dir, 1, engine::kRealAnatomyPath, warnings);
    }
  }
  baselineVolumes_ = load.baselineVolumes;
  startLoad(load);
}

ViewerApp::~ViewerApp() {
  worker_.reset();  // joins the render thread before the textures and sessions go
  loading_.reset();
  viewTexture_.release();
  for (Texture& t : sliceTextures_) t.release();
  if (renderContext_) glfwDestroyWindow(renderContext_);
}

void ViewerApp::setRenderer(const std::string& name) {
  engine::checkRendererName(name);
  if (worker_ && worker_->rendererName() == name) return;
  std::function<void(bool)> gpuContext;
  if (name == "gpu") {
    if (!gpuAvailable_)
      throw Error("--renderer gpu: this window has no OpenGL 4.5 core context (use fast)");
    if (!renderContext_) {  // hidden, sharing the window's textures: the render thread's
      glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
      renderContext_ = glfwCreateWindow(16, 16, "boldray render", nullptr, window_);
      glfwWindowHint(GLFW_VISIBLE, GLFW_TRUE);
      if (!renderContext_) throw Error("--renderer gpu: no second OpenGL context to render on");
    }
    GLFWwindow* context = renderContext_;
    gpuContext = [context](bool on) { glfwMakeContextCurrent(on ? context : nullptr); };
  }
  worker_.reset();  // its frames (and GPU textures) go with it
  gpuTexture_ = 0;
  submitted_.reset();
  worker_ = std::make_unique<RenderWorker>(
      name, &controller_.colormaps(), [] { glfwPostEmptyEvent(); }, gpuContext);
}

void ViewerApp::onDrop(int count, const char** paths) {
  for (int i = 0; i < count; ++i) dropped_.emplace_back(paths[i]);
}

void ViewerApp::dropFiles(const std::vector<std::string>& paths) {
  dropped_.insert(dropped_.end(), paths.begin(), paths.end());
}

void ViewerApp::startLoad(engine::LoadOptions options) {
  if (loading_) {
    error_ = "a file is still loading; try again when it has finished";
    return;
  }
  loading_ = std::make_unique<BackgroundLoad>(std::move(options));
}

void ViewerApp::loadFile(const std::string& path, int role) {
  engine::LoadOptions load = controller_.session ? controller_.session->load : options_.load;
  try {
    if (role == 0) role = looksFunctional(path) ? 2 : 1;
  } catch (const std::exception& e) {
    error_ = e.what();
    return;
  }
  if (role == 2) {
    if (!controller_.session) {
      error_ = "open an anatomy before a functional run";
      return;
    }
    load.funcPath = path;
  } else {
    load.anatPath = path;
  }
  startLoad(load);
}

void ViewerApp::pollLoad() {
  if (!dropped_.empty()) {
    std::vector<std::string> paths = std::move(dropped_);
    dropped_.clear();
    // Two files at once: the anatomy and its run; one file: whichever it looks like.
    std::string anat, func;
    for (const std::string& p : paths) {
      try {
        (looksFunctional(p) ? func : anat) = p;
      } catch (const std::exception& e) {
        error_ = e.what();
      }
    }
    if (!anat.empty() && !func.empty()) {
      engine::LoadOptions load = controller_.session ? controller_.session->load : options_.load;
      load.anatPath = anat;
      load.funcPath = func;
      startLoad(load);
    } else if (!anat.empty() || !func.empty()) {
      loadFile(anat.empty() ? func : anat, anat.empty() ? 2 : 1);
    }
  }
  if (!loading_ || !loading_->ready()) return;
  std::unique_ptr<BackgroundLoad> done = std::move(loading_);
  try {
    adopt(done->take());
  } catch (const std::exception& e) {
    error_ = e.what();
    std::fprintf(stderr, "boldray view: %s\n", e.what());
    if (!controller_.session)
      controller_.status = "nothing loaded: open a file (File section) or drop one here";
  }
}

void ViewerApp::pollLive() {
  Session* s = controller_.session.get();
  if (!s || !s->live) return;
  if (!s->feed) s->feed = std::make_unique<LiveFeed>(s->live, [] { glfwPostEmptyEvent(); });
  s->live->setShown(controller_.settings.modelShown);  // the model panel's, for the next volumes
  for (const std::string& m : s->feed->takeMessages()) {
    std::fprintf(stderr, "boldray view: %s\n", m.c_str());
    controller_.status = m;
  }
  std::unique_lock lock(s->studyMutex, std::try_to_lock);  // the worker is drawing: next frame
  if (!lock || !s->feed->apply()) return;
  ++s->version;
  controller_.liveGrew();
}

void ViewerApp::adopt(std::shared_ptr<Session> s) {
  const bool first = !controller_.session;
  controller_.adopt(std::move(s));
  if (first) {  // the command line's layers, once there is a study to load them with
    if (options_.scenePicture) {
      try {
        applyPictureOptions(*controller_.session, *options_.scenePicture, controller_.colormaps(),
                            controller_.settings, controller_.camera);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "boldray view: --scene: %s\n", e.what());
        controller_.status = e.what();
      }
    }
    controller_.settings.showThroughMm = options_.showThroughMm;
    for (const engine::OverlayOptions& o : options_.overlays) {
      try {
        controller_.addLayer(engine::overlayText(o));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "boldray view: %s\n", e.what());
        controller_.status = e.what();
      }
    }
  }
  warnings_ = controller_.session->data().warnings;
  for (const std::string& w : warnings_) std::fprintf(stderr, "warning: %s\n", w.c_str());
  baselineVolumes_ = controller_.session->load.baselineVolumes;
  pendingLoad_ = controller_.session->load;
  std::snprintf(eventsPath_, sizeof eventsPath_, "%s", pendingLoad_.eventsPath.c_str());
  error_.clear();
}

ViewSize ViewerApp::viewSize() const {
  const auto [w, h] = viewPixels();
  return {w, h, viewRect_.h};
}

void ViewerApp::clickSlice(SliceAxis axis, double fx, double fy) {
  const SlicePlane& p = slicePlanes_[static_cast<std::size_t>(axis)];
  const Vec3 w = worldAtPixel(p, fx * p.width - 0.5, fy * p.height - 0.5);
  for (int a = 0; a < 3; ++a)
    if (p.uWorld[a] != 0 || p.vWorld[a] != 0) controller_.crosshairWorld[a] = w[a];
}

std::pair<int, int> ViewerApp::viewPixels() const {
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  return {std::max(16, static_cast<int>(viewRect_.w * scale.x)),
          std::max(16, static_cast<int>(viewRect_.h * scale.y))};
}

void ViewerApp::requestRender() {
  if (!controller_.session) return;
  const auto [w, h] = viewPixels();
  RenderRequest r;
  r.session = controller_.session;
  r.studyVersion = controller_.session->version;
  r.settings = controller_.settings;
  r.control = controller_.camera;
  r.camera = orbitCamera(controller_.camera, controller_.session->study->framedSphereWorld(), w, h);
  // Playing at the acquisition rate leaves time to refine each time point; playing as fast as
  // possible changes the time point every frame and so stays interactive.
  const bool interacting =
      secondsBetween(controller_.lastChange, Clock::now()) < kInteractiveSeconds;
  r.fullResolution = !interacting;
  r.width = r.fullResolution ? w : std::max(32, static_cast<int>(w * interactiveScale_));
  r.height = r.fullResolution ? h : std::max(32, static_cast<int>(h * interactiveScale_));
  if (submitted_) {
    RenderRequest sameSize = r;
    sameSize.width = submitted_->width;
    sameSize.height = submitted_->height;
    const bool sameView = sameRequest(sameSize, *submitted_);
    // Unchanged: nothing to do, unless the last frame was reduced and the user has stopped.
    if (sameView && (submitted_->fullResolution || !r.fullResolution)) return;
    if (sameView && !worker_->idle()) return;  // refine once the reduced frame is done
  }
  r.serial = ++serial_;
  submitted_ = r;
  worker_->submit(std::move(r));
}

void ViewerApp::pollRenderWorker() {
  std::optional<RenderResult> result = worker_->poll();
  if (!result) return;
  if (!result->error.empty()) {
    error_ = result->error;
    return;
  }
  if (result->request.movie) return;  // the panel reports the export from its job
  if (!result->request.savePath.empty()) {
    controller_.status = "saved " + result->request.savePath;
    return;  // a screenshot: the view on screen stays as it is
  }
  gpuTexture_ = result->gpuTexture;
  if (!gpuTexture_) {
    const io::Rgb8Image rgb = toRgb8(result->frame);
    viewTexture_.upload(rgb.rgb.data(), rgb.width, rgb.height, false);
  }
  lastRenderMs_ = result->renderMs;
  if (!result->request.fullResolution) {
    // Aim the next reduced frame at the target rate, leaving a quarter of each frame to the
    // window and the hand-over: pixels scale with time.
    const double targetMs = 750.0 / targetFps_;
    const double ratio = targetMs / std::max(result->renderMs, 1.0);
    interactiveScale_ = std::clamp(interactiveScale_ * std::sqrt(ratio), 0.08, 1.0);
  }
  shown_ = std::move(result->request);
  const auto now = Clock::now();
  shownTimes_.push_back(now);
  while (!shownTimes_.empty() && secondsBetween(shownTimes_.front(), now) > 1.0)
    shownTimes_.pop_front();
}

bool ViewerApp::settled() const {
  return !loading_ && worker_->idle() && submitted_ && shown_ &&
         shown_->serial == submitted_->serial && shown_->fullResolution &&
         secondsBetween(controller_.lastChange, Clock::now()) >= kInteractiveSeconds;
}

std::optional<Vec3> ViewerApp::surfaceAt(const ViewRect& rect, double mouseX, double mouseY) const {
  return controller_.surfaceAt((mouseX - rect.x) / rect.w, (mouseY - rect.y) / rect.h);
}

void ViewerApp::handleViewInput(const ViewRect& rect) {
  ImGuiIO& io = ImGui::GetIO();
  const bool hovered = ImGui::IsItemHovered();
  for (int b = 0; b < 3; ++b) {
    if (hovered && ImGui::IsMouseClicked(b)) {
      dragging_[b] = true;
      dragTravel_ = 0;
    }
    if (!ImGui::IsMouseDown(b)) {
      if (dragging_[b] && b == 0 && dragTravel_ < 3 && hovered && !ImGui::IsMouseDoubleClicked(0))
        controller_.pick((io.MousePos.x - rect.x) / rect.w, (io.MousePos.y - rect.y) / rect.h);
      dragging_[b] = false;
    }
  }
  const double dx = io.MouseDelta.x, dy = io.MouseDelta.y;
  if (dragging_[0] || dragging_[1] || dragging_[2]) dragTravel_ += std::abs(dx) + std::abs(dy);
  if (controller_.session && (dx != 0 || dy != 0) && dragTravel_ >= 3) {
    if (dragging_[0])
      controller_.orbit(dx, dy);
    else if (dragging_[1] || dragging_[2])
      controller_.pan(dx, dy);
  }
  if (hovered && io.MouseWheel != 0) controller_.zoom(io.MouseWheel);
  if (hovered && ImGui::IsMouseDoubleClicked(0)) controller_.resetCamera();
}

void ViewerApp::handleKeys() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || !controller_.session) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) controller_.togglePlay(Clock::now());
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) controller_.setTime(controller_.settings.time + 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) controller_.setTime(controller_.settings.time - 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME)) controller_.setTime(0);
  if (ImGui::IsKeyPressed(GLFW_KEY_END)) controller_.setTime(controller_.session->timePoints() - 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_1)) controller_.setMode(RenderMode::Structural);
  if (ImGui::IsKeyPressed(GLFW_KEY_2)) controller_.setMode(RenderMode::Functional);
  if (ImGui::IsKeyPressed(GLFW_KEY_3)) controller_.setMode(RenderMode::Combined);
  if (ImGui::IsKeyPressed(GLFW_KEY_M))
    controller_.setMode(
        static_cast<RenderMode>((static_cast<int>(controller_.settings.mode) + 1) % 3));
  if (ImGui::IsKeyPressed(GLFW_KEY_R)) controller_.resetCamera();
  if (ImGui::IsKeyPressed(GLFW_KEY_L)) controller_.playback.loop = !controller_.playback.loop;
}

void ViewerApp::captureWindow(const std::string& path) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  io::Rgb8Image image;
  image.width = w;
  image.height = h;
  image.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  std::vector<std::uint8_t> rows(image.rgb.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  const std::size_t stride = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y)  // GL's rows go bottom to top
    std::copy_n(&rows[static_cast<std::size_t>(h - 1 - y) * stride], stride,
                &image.rgb[static_cast<std::size_t>(y) * stride]);
  io::writePng(path, image);
}

void ViewerApp::saveFigure(const std::string& path, const std::string& layout) {
  if (!controller_.session) {
    error_ = "nothing to save: no data loaded";
    return;
  }
  RenderRequest r = fullViewRequest();
  r.savePath = path;
  figure::FigureRequest request;
  request.layout = layout;
  request.colorbar = request.orientationLabels = true;
  request.scaleBarMm = -1;                                    // a round length
  if (!layout.empty()) figure::parseFigureLayout(layout, 0);  // a bad layout: the script's error
  r.figure = request;
  worker_->submit(std::move(r));
}

void ViewerApp::saveView(const std::string& path) {
  if (!controller_.session) {
    error_ = "nothing to save: no data loaded";
    return;
  }
  RenderRequest r = fullViewRequest();
  r.savePath = path;
  worker_->submit(std::move(r));
}

RenderRequest ViewerApp::fullViewRequest() {
  RenderRequest r;
  r.session = controller_.session;
  r.studyVersion = controller_.session->version;
  r.settings = controller_.settings;
  std::tie(r.width, r.height) = viewPixels();
  r.control = controller_.camera;
  r.camera = orbitCamera(controller_.camera, controller_.session->study->framedSphereWorld(),
                         r.width, r.height);
  r.serial = ++serial_;
  return r;
}

void ViewerApp::exportMovie(const std::string& path, bool turntable, std::optional<int> count) {
  std::snprintf(moviePath_, sizeof moviePath_, "%s", path.c_str());
  movieKind_ = turntable ? 0 : 1;
  if (count) (turntable ? movieFrames_ : movieFramesPerVolume_) = *count;
  startMovie();
}

void ViewerApp::startMovie() {
  if (!controller_.session || (movieJob_ && !movieJob_->finished)) return;
  movieJob_ = std::make_shared<MovieJob>();
  movieJob_->path = moviePath_;
  movieJob_->spec.turntable = movieKind_ == 0;
  movieJob_->spec.frames = std::max(2, movieFrames_);
  movieJob_->spec.framesPerVolume = std::max(1, movieFramesPerVolume_);
  movieJob_->spec.fps = std::max(0.1f, movieFps_);
  RenderRequest r = fullViewRequest();
  r.movie = movieJob_;
  worker_->submit(std::move(r));
}

std::string ViewerApp::commandLine() const {
  if (!controller_.session) return {};
  const auto [w, h] = viewPixels();
  return renderCommandLine(*controller_.session, controller_.settings, controller_.camera,
                           controller_.colormaps(), w, h);
}

void ViewerApp::writeState(const std::string& path) {
  nlohmann::json j;
  j["loaded"] = controller_.session != nullptr;
  j["error"] = error_;
  j["warnings"] = warnings_;
  j["status"] = controller_.status;
  j["mode"] = std::string(renderModeName(controller_.settings.mode));
  j["time"] = controller_.settings.time;
  j["timeFraction"] = controller_.settings.timeFraction;
  j["playing"] = controller_.playback.playing;
  j["speed"] = kSpeedNames[controller_.playback.speedIndex];
  j["camera"] = {{"azimuth", controller_.camera.azimuthDeg},
                 {"elevation", controller_.camera.elevationDeg},
                 {"zoom", controller_.camera.zoom},
                 {"panRight", controller_.camera.panRightMm},
                 {"panUp", controller_.camera.panUpMm}};
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  j["view"] = {{"x", viewRect_.x * scale.x},
               {"y", viewRect_.y * scale.y},
               {"width", viewRect_.w * scale.x},
               {"height", viewRect_.h * scale.y}};
  j["renderer"] = std::string(worker_->rendererName());
  j["lastRenderMs"] = lastRenderMs_;
  j["viewFps"] = shownTimes_.size();
  if (shown_)
    j["shown"] = {{"width", shown_->width},
                  {"height", shown_->height},
                  {"fullResolution", shown_->fullResolution}};
  if (controller_.session && controller_.session->feed) {
    const LiveFeed& feed = *controller_.session->feed;
    std::size_t flagged = 0;
    for (const engine::LiveVolume& v : feed.volumes()) flagged += v.flagged;
    j["live"] = {{"volumes", feed.volumes().size()},
                 {"ended", feed.ended()},
                 {"following", controller_.followLive},
                 {"flagged", flagged},
                 {"modelVoxelsShown", controller_.session->study->model()
                                          ? controller_.session->study->model()->shown.size()
                                          : 0},
                 {"modelSummary", controller_.session->study->model()
                                      ? controller_.session->study->model()->summary()
                                      : ""}};
  }
  if (controller_.session) {
    j["anat"] = controller_.session->load.anatPath;
    j["func"] = controller_.session->load.funcPath;
    j["timePoints"] = controller_.session->timePoints();
    j["threshold"] = controller_.settings.threshold;
    const Readout r =
        readoutAt(*controller_.session, controller_.crosshairWorld, controller_.settings.time);
    j["crosshair"] = {{"world", {r.world.x, r.world.y, r.world.z}},
                      {"anatomyVoxel", r.anatomyVoxel},
                      {"anatomyValue", r.anatomyValue},
                      {"functionalInside", r.functionalInside},
                      {"functionalVoxel", r.functionalVoxel},
                      {"activity", r.activity},
                      {"label", atlasLabelAt(r.world)}};
    j["clusters"] = clusterState();
    j["transparentThreshold"] = controller_.settings.transparentThreshold;
    nlohmann::json layers = nlohmann::json::array();
    for (const ViewLayer& layer : controller_.settings.layers)
      layers.push_back(
          {{"text", engine::overlayText(layer.options)},
           {"visible", layer.visible},
           {"value", controller_.session->study->overlayReadout(layer.options, r.world)}});
    j["layers"] = layers;
    j["showThrough"] = controller_.settings.showThroughMm;
    j["timeCourse"] = timeCourse_.values;
    j["renderCommand"] = commandLine();
  }
  std::ofstream(path) << j.dump(2) << '\n';
}

double ViewerApp::nextWakeSeconds() const {
  if (loading_ || controller_.scriptPending()) return 0.03;
  if (!settled() && worker_->idle()) return 0.03;     // a refinement is due soon
  if (movieJob_ && !movieJob_->finished) return 0.1;  // the export's progress bar
  if (controller_.playback.playing && controller_.playback.interpolate)
    return 0.001;  // continuous time: the next frame when it can
  if (controller_.playback.playing && controller_.session && controller_.session->hasFunctional()) {
    const double speed = kSpeeds[controller_.playback.speedIndex];
    const double tr = controller_.session->data().functional->repetitionTimeSeconds();
    if (speed > 0 && tr > 0)
      return std::clamp(tr / speed - secondsBetween(controller_.playback.lastStep, Clock::now()),
                        0.001, 0.5);
  }
  return 0.5;
}

int ViewerApp::run() {
  while (!glfwWindowShouldClose(window_) && !controller_.quit) {
    const auto frameStart = Clock::now();
    // Draw only when something happened: input, a finished frame (the worker posts an empty
    // event), a playback step or a pending refinement. On a 2-core machine every window frame
    // drawn (and copied by the X server) is time taken from the ray caster.
    glfwWaitEventsTimeout(nextWakeSeconds());
    pollLoad();
    pollRenderWorker();
    pollLive();
    controller_.advancePlayback(
        Clock::now(),
        shown_ && submitted_ &&
            shown_->serial ==
                submitted_
                    ->serial);  // after the poll: the next time point goes out in this same frame

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    drawFrame();
    handleKeys();
    ImGui::Render();
    requestRender();

    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    glViewport(0, 0, w, h);
    glClearColor(0.08f, 0.08f, 0.09f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    controller_.stepScript(Clock::now());  // after drawing, so a screenshot reads this frame
    glfwSwapBuffers(window_);
    // About 60 UI frames a second at most: the ray caster needs the cores more.
    std::this_thread::sleep_until(frameStart + std::chrono::milliseconds(16));
  }
  return controller_.exitStatus;
}

int runViewer(const ViewerOptions& requested) {
  ViewerOptions options = requested;
  options.renderer = engine::resolveRendererName(requested.renderer);
  if (requested.renderer == "auto" && !engine::autoRenderer().notice.empty())
    std::fprintf(stderr, "boldray view: %s\n", engine::autoRenderer().notice.c_str());
  glfwSetErrorCallback(
      [](int, const char* text) { std::fprintf(stderr, "boldray view: GLFW: %s\n", text); });
  if (!glfwInit()) throw NoDisplayError("no display to open a window on (is DISPLAY set?)");
  const auto [width, height] = engine::parseSize(options.windowSize);
  // OpenGL 4.5 core where there is one (the GPU backend's shaders need it), else 3.3 core,
  // which is all the CPU backends need to show their frames.
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = nullptr;
  for (const auto& [major, minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, major);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, minor);
    if ((window = glfwCreateWindow(width, height, "boldray", nullptr, nullptr))) break;
    if (requested.renderer == "gpu") break;  // no 4.5: the error below says so
  }
  if (!window) {
    glfwTerminate();
    if (requested.renderer == "gpu")
      throw Error("view --renderer gpu: no OpenGL 4.5 core window here (try --renderer fast)");
    throw NoDisplayError("cannot open an OpenGL 3.3 window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  const int version = glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MAJOR) * 10 +
                      glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MINOR);
  if (requested.renderer == "auto" && options.renderer == "gpu" && version < 45) {
    std::fprintf(stderr,
                 "boldray view: the window has OpenGL %d.%d, the GPU backend needs 4.5: "
                 "rendering with the fast CPU renderer\n",
                 version / 10, version % 10);
    options.renderer = "fast";
  }
  int status = 1;
  {
    ViewerApp app(window, options);
    glfwSetWindowUserPointer(window, &app);
    glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
      static_cast<ViewerApp*>(glfwGetWindowUserPointer(w))->onDrop(count, paths);
    });
    status = app.run();
    glfwSetDropCallback(window, nullptr);
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace boldray::viewer
