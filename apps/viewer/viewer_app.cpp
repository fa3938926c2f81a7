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

namespace boldray::viewer {
namespace {

constexpr double kInteractiveSeconds = 0.25;  // after the last change, refine to full size
constexpr double kSettleTimeoutSeconds = 120;

double secondsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool sameRequest(const RenderRequest& a, const RenderRequest& b) {
  const OrbitCamera &ca = a.camera, &cb = b.camera;
  return a.session == b.session && a.settings == b.settings && a.width == b.width &&
         a.height == b.height && ca.azimuthDeg == cb.azimuthDeg &&
         ca.elevationDeg == cb.elevationDeg && ca.zoom == cb.zoom &&
         ca.panRightMm == cb.panRightMm && ca.panUpMm == cb.panUpMm &&
         ca.distanceMm == cb.distanceMm;
}

/// The voxel of the most active time point with the largest |activity|, in world mm; the
/// anatomy's centre without a functional run. The crosshair starts there.
Vec3 mostActiveWorld(const Session& s) {
  if (!s.hasFunctional()) return s.data().anatomy.grid.centreWorld();
  const FunctionalSeries& f = *s.data().functional;
  const auto clustered = s.clustered();
  std::int64_t best = -1;
  double bestValue = -1;
  const engine::ActivityReader activity =
      s.study->activityReader(s.mostActiveTime, clustered.get());
  for (std::int64_t i = 0; i < f.grid().voxelCount(); ++i) {
    const double a = std::abs(activity(i));
    if (a > bestValue) bestValue = a, best = i;
  }
  const auto& d = f.grid().dims;
  return f.grid().worldFromVoxel.transformPoint(
      {double(best % d[0]), double(best / d[0] % d[1]), double(best / (d[0] * d[1]))});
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
    : window_(window), options_(options) {
  for (const std::string& name : availableColormaps()) colormaps_.push_back(loadColormap(name));
  if (colormaps_.empty()) throw Error("no colour maps found (data/colormaps)");
  gpuAvailable_ = glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MAJOR) * 10 +
                      glfwGetWindowAttrib(window, GLFW_CONTEXT_VERSION_MINOR) >=
                  45;  // as runViewer checks before choosing the GPU for auto
  setRenderer(options.renderer);
  if (!options.script.empty()) script_ = parseScript(options.script);
  if (!options.atlas.empty()) setAtlas(options.atlas, options.atlasLabels);
  engine::LoadOptions load = options.load;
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
      name, &colormaps_, [] { glfwPostEmptyEvent(); }, gpuContext);
}

void ViewerApp::onDrop(int count, const char** paths) {
  for (int i = 0; i < count; ++i) dropped_.emplace_back(paths[i]);
}

void ViewerApp::startLoad(engine::LoadOptions options) {
  if (loading_) {
    error_ = "a file is still loading; try again when it has finished";
    return;
  }
  loading_ = std::make_unique<BackgroundLoad>(std::move(options));
}

void ViewerApp::loadFile(const std::string& path, int role) {
  engine::LoadOptions load = session_ ? session_->load : options_.load;
  try {
    if (role == 0) role = looksFunctional(path) ? 2 : 1;
  } catch (const std::exception& e) {
    error_ = e.what();
    return;
  }
  if (role == 2) {
    if (!session_) {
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
      engine::LoadOptions load = session_ ? session_->load : options_.load;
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
    if (!session_) status_ = "nothing loaded: open a file (File section) or drop one here";
  }
}

void ViewerApp::adopt(std::shared_ptr<Session> s) {
  const bool first = !session_;
  session_ = std::move(s);
  warnings_ = session_->data().warnings;
  for (const std::string& w : warnings_) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const RenderMode mode = settings_.mode;
  settings_ = defaultSettings(*session_, colormaps_);
  if (!first && (mode == RenderMode::Structural || session_->hasFunctional()))
    settings_.mode = mode;
  baselineVolumes_ = session_->load.baselineVolumes;
  pendingLoad_ = session_->load;
  std::snprintf(eventsPath_, sizeof eventsPath_, "%s", pendingLoad_.eventsPath.c_str());
  crosshairWorld_ = mostActiveWorld(*session_);
  error_.clear();
  char text[160];
  std::snprintf(text, sizeof text, "loaded in %.2f s", session_->loadSeconds);
  status_ = text;
  noteChange();
}

void ViewerApp::setMode(RenderMode mode) {
  if (mode != RenderMode::Structural && session_ && !session_->hasFunctional()) {
    status_ = "the functional and combined modes need a functional run";
    return;
  }
  settings_.mode = mode;
  noteChange();
}

void ViewerApp::setTime(std::int64_t t) {
  if (!session_ || !session_->hasFunctional()) return;
  settings_.time = std::clamp<std::int64_t>(t, 0, session_->timePoints() - 1);
  settings_.timeFraction = 0;
  noteChange();
}

void ViewerApp::resetCamera() {
  camera_ = CameraControl{};
  noteChange();
}

void ViewerApp::advancePlayback() {
  if (!playing_ || !session_ || session_->timePoints() < 2) return;
  const auto now = Clock::now();
  const double speed = kSpeeds[speedIndex_];
  const double tr = session_->data().functional->repetitionTimeSeconds();
  bool step = false;
  if (speed == 0 || tr <= 0) {
    // As fast as possible: the next time point once the last one is on screen.
    step = shown_ && submitted_ && shown_->serial == submitted_->serial;
  } else {
    step = secondsBetween(lastStep_, now) >= tr / speed;
  }
  if (interpolate_ && speed > 0 && tr > 0) {
    // Smooth playback: time moves on continuously, frames between time points interpolated.
    const double shown = double(settings_.time) + settings_.timeFraction +
                         secondsBetween(lastStep_, now) * speed / tr;
    lastStep_ = now;
    const double end = double(session_->timePoints() - 1);
    double t = shown > end ? (loop_ ? std::fmod(shown, end) : end) : shown;
    if (shown > end && !loop_) playing_ = false;
    settings_.time = static_cast<std::int64_t>(std::floor(t));
    settings_.timeFraction = t - std::floor(t);
    noteChange();
    return;
  }
  if (!step) return;
  lastStep_ = now;
  std::int64_t next = settings_.time + 1;
  if (next >= session_->timePoints()) {
    if (!loop_) {
      playing_ = false;
      return;
    }
    next = 0;
  }
  setTime(next);
}

std::pair<int, int> ViewerApp::viewPixels() const {
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  return {std::max(16, static_cast<int>(viewRect_.w * scale.x)),
          std::max(16, static_cast<int>(viewRect_.h * scale.y))};
}

void ViewerApp::requestRender() {
  if (!session_) return;
  const auto [w, h] = viewPixels();
  RenderRequest r;
  r.session = session_;
  r.settings = settings_;
  r.control = camera_;
  r.camera = orbitCamera(camera_, session_->study->framedSphereWorld(), w, h);
  // Playing at the acquisition rate leaves time to refine each time point; playing as fast as
  // possible changes the time point every frame and so stays interactive.
  const bool interacting = secondsBetween(lastChange_, Clock::now()) < kInteractiveSeconds;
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
    status_ = "saved " + result->request.savePath;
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
         secondsBetween(lastChange_, Clock::now()) >= kInteractiveSeconds;
}

void ViewerApp::pick(const ViewRect& rect, double mouseX, double mouseY) {
  if (!session_) return;
  if (const auto hit = surfaceAt(rect, mouseX, mouseY))
    crosshairWorld_ = *hit;
  else
    status_ = "nothing visible under the cursor";
}

std::optional<Vec3> ViewerApp::surfaceAt(const ViewRect& rect, double mouseX, double mouseY) const {
  const auto [w, h] = viewPixels();
  const CameraFrame frame =
      cameraFrame(orbitCamera(camera_, session_->study->framedSphereWorld(), w, h), w, h);
  const double x = (mouseX - rect.x) / rect.w * w, y = (mouseY - rect.y) / rect.h * h;
  const Ray ray = frame.rayThroughPixel(x, y);
  // The picture's own scene, mode and clip planes: the surface the user clicked.
  const auto clustered = session_->clustered();
  return session_->study->pick(pickingScene(*session_, settings_, colormaps_),
                               renderParamsFor(*session_, settings_), ray, settings_.time,
                               clustered.get());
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
        pick(rect, io.MousePos.x, io.MousePos.y);
      dragging_[b] = false;
    }
  }
  const double dx = io.MouseDelta.x, dy = io.MouseDelta.y;
  if (dragging_[0] || dragging_[1] || dragging_[2]) dragTravel_ += std::abs(dx) + std::abs(dy);
  if (session_ && (dx != 0 || dy != 0) && dragTravel_ >= 3) {
    if (dragging_[0]) {
      orbitByDrag(camera_, dx, dy);
      noteChange();
    } else if (dragging_[1] || dragging_[2]) {
      const auto [w, h] = viewPixels();
      panByDrag(camera_, orbitCamera(camera_, session_->study->framedSphereWorld(), w, h),
                static_cast<int>(rect.h), dx, dy);
      noteChange();
    }
  }
  if (hovered && io.MouseWheel != 0) {
    zoomByWheel(camera_, io.MouseWheel);
    noteChange();
  }
  if (hovered && ImGui::IsMouseDoubleClicked(0)) resetCamera();
}

void ViewerApp::handleKeys() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || !session_) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) {
    playing_ = !playing_;
    lastStep_ = Clock::now();
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) setTime(settings_.time + 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) setTime(settings_.time - 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME)) setTime(0);
  if (ImGui::IsKeyPressed(GLFW_KEY_END)) setTime(session_->timePoints() - 1);
  if (ImGui::IsKeyPressed(GLFW_KEY_1)) setMode(RenderMode::Structural);
  if (ImGui::IsKeyPressed(GLFW_KEY_2)) setMode(RenderMode::Functional);
  if (ImGui::IsKeyPressed(GLFW_KEY_3)) setMode(RenderMode::Combined);
  if (ImGui::IsKeyPressed(GLFW_KEY_M))
    setMode(static_cast<RenderMode>((static_cast<int>(settings_.mode) + 1) % 3));
  if (ImGui::IsKeyPressed(GLFW_KEY_R)) resetCamera();
  if (ImGui::IsKeyPressed(GLFW_KEY_L)) loop_ = !loop_;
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

void ViewerApp::saveView(const std::string& path) {
  if (!session_) {
    error_ = "nothing to save: no data loaded";
    return;
  }
  RenderRequest r = fullViewRequest();
  r.savePath = path;
  worker_->submit(std::move(r));
}

RenderRequest ViewerApp::fullViewRequest() {
  RenderRequest r;
  r.session = session_;
  r.settings = settings_;
  std::tie(r.width, r.height) = viewPixels();
  r.control = camera_;
  r.camera = orbitCamera(camera_, session_->study->framedSphereWorld(), r.width, r.height);
  r.serial = ++serial_;
  return r;
}

void ViewerApp::exportMovie() {
  if (!session_ || (movieJob_ && !movieJob_->finished)) return;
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
  if (!session_) return {};
  const auto [w, h] = viewPixels();
  return renderCommandLine(*session_, settings_, camera_, colormaps_, w, h);
}

void ViewerApp::writeState(const std::string& path) {
  nlohmann::json j;
  j["loaded"] = session_ != nullptr;
  j["error"] = error_;
  j["warnings"] = warnings_;
  j["status"] = status_;
  j["mode"] = std::string(renderModeName(settings_.mode));
  j["time"] = settings_.time;
  j["timeFraction"] = settings_.timeFraction;
  j["playing"] = playing_;
  j["speed"] = kSpeedNames[speedIndex_];
  j["camera"] = {{"azimuth", camera_.azimuthDeg},
                 {"elevation", camera_.elevationDeg},
                 {"zoom", camera_.zoom},
                 {"panRight", camera_.panRightMm},
                 {"panUp", camera_.panUpMm}};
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
  if (session_) {
    j["anat"] = session_->load.anatPath;
    j["func"] = session_->load.funcPath;
    j["timePoints"] = session_->timePoints();
    j["threshold"] = settings_.threshold;
    const Readout r = readoutAt(*session_, crosshairWorld_, settings_.time);
    j["crosshair"] = {{"world", {r.world.x, r.world.y, r.world.z}},
                      {"anatomyVoxel", r.anatomyVoxel},
                      {"anatomyValue", r.anatomyValue},
                      {"functionalInside", r.functionalInside},
                      {"functionalVoxel", r.functionalVoxel},
                      {"activity", r.activity},
                      {"label", atlasLabelAt(r.world)}};
    j["clusters"] = clusterState();
    j["transparentThreshold"] = settings_.transparentThreshold;
    j["timeCourse"] = timeCourse_.values;
    j["renderCommand"] = commandLine();
  }
  std::ofstream(path) << j.dump(2) << '\n';
}

void ViewerApp::runScript() {
  if (scriptNext_ >= script_.size()) {
    if (!script_.empty() && settled()) quit_ = true;  // a script ends the session
    return;
  }
  const auto now = Clock::now();
  if (now < scriptWaitUntil_) return;
  // Playback never settles, so a playing script goes on without waiting for the frame; but never
  // during a load, whose study the next line may need.
  if (loading_ || (!settled() && !playing_)) {
    if (scriptSettleStart_ == Clock::time_point{}) scriptSettleStart_ = now;
    if (secondsBetween(scriptSettleStart_, now) > kSettleTimeoutSeconds) {
      std::fprintf(stderr, "boldray view: the script timed out waiting for a frame\n");
      exitStatus_ = 1;
      quit_ = true;
    }
    return;
  }
  scriptSettleStart_ = {};
  const ScriptCommand& c = script_[scriptNext_++];
  try {
    runScriptCommand(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray view: script line %d: %s\n", c.line, e.what());
    exitStatus_ = 1;
    quit_ = true;
  }
}

void ViewerApp::runScriptCommand(const ScriptCommand& c) {
  const std::string& v = c.verb;
  const auto arg = [&](std::size_t i) { return numberArg(c, i); };
  if (v == "load") {
    loadFile(c.args[0], 0);
  } else if (v == "drop") {
    std::vector<const char*> paths;
    for (const std::string& p : c.args) paths.push_back(p.c_str());
    onDrop(static_cast<int>(paths.size()), paths.data());
  } else if (v == "load-anat") {
    loadFile(c.args[0], 1);
  } else if (v == "load-func") {
    loadFile(c.args[0], 2);
  } else if (v == "mode") {
    const std::map<std::string, RenderMode> modes{{"structural", RenderMode::Structural},
                                                  {"functional", RenderMode::Functional},
                                                  {"combined", RenderMode::Combined}};
    if (!modes.count(c.args[0])) throw Error("unknown mode '" + c.args[0] + "'");
    setMode(modes.at(c.args[0]));
  } else if (v == "time") {
    if (!session_) throw Error("time: nothing is loaded");
    const double t = arg(0);
    setTime(static_cast<std::int64_t>(std::floor(t)));
    if (t > std::floor(t) && settings_.time + 1 < session_->timePoints())
      settings_.timeFraction = t - std::floor(t);
  } else if (v == "movie") {
    std::snprintf(moviePath_, sizeof moviePath_, "%s", c.args[0].c_str());
    if (c.args[1] != "turntable" && c.args[1] != "time")
      throw Error("movie KIND is turntable or time, not '" + c.args[1] + "'");
    movieKind_ = c.args[1] == "turntable" ? 0 : 1;
    if (c.args.size() > 2) (movieKind_ == 0 ? movieFrames_ : movieFramesPerVolume_) = int(arg(2));
    exportMovie();
  } else if (v == "renderer") {
    setRenderer(c.args[0]);
  } else if (v == "mip" || v == "cutaway" || v == "shading") {
    if (c.args[0] != "on" && c.args[0] != "off") throw Error(v + " takes on or off");
    (v == "mip"       ? settings_.maximumProjection
     : v == "cutaway" ? settings_.cutaway
                      : settings_.shading) = c.args[0] == "on";
    noteChange();
  } else if (v == "clip") {
    if (c.args[0] == "off") {
      for (ViewClipPlane& p : settings_.clipPlanes) p.enabled = false;
    } else {
      if (c.args.size() != 3) throw Error("clip takes AZIMUTH ELEVATION OFFSET, or off");
      const auto free = std::find_if(settings_.clipPlanes.begin(), settings_.clipPlanes.end(),
                                     [](const ViewClipPlane& p) { return !p.enabled; });
      if (free == settings_.clipPlanes.end()) throw Error("clip: 3 planes already");
      *free = {true, arg(0), arg(1), arg(2)};
    }
    noteChange();
  } else if (v == "play") {
    playing_ = true;
    lastStep_ = Clock::now();
  } else if (v == "speed") {
    const std::map<std::string, int> speeds{{"1", 0}, {"2", 1}, {"5", 2}, {"10", 3}, {"max", 4}};
    if (!speeds.count(c.args[0])) throw Error("speed '" + c.args[0] + "' is not 1, 2, 5, 10, max");
    speedIndex_ = speeds.at(c.args[0]);
  } else if (v == "pause") {
    playing_ = false;
  } else if (v == "drag") {
    const bool pan = c.args.size() > 2 && c.args[2] == "right";
    if (pan && session_) {
      const auto [w, h] = viewPixels();
      panByDrag(camera_, orbitCamera(camera_, session_->study->framedSphereWorld(), w, h),
                static_cast<int>(viewRect_.h), arg(0), arg(1));
    } else {
      orbitByDrag(camera_, arg(0), arg(1));
    }
    noteChange();
  } else if (v == "wheel") {
    zoomByWheel(camera_, arg(0));
    noteChange();
  } else if (v == "reset-camera") {
    resetCamera();
  } else if (v == "click-view") {
    pick(viewRect_, viewRect_.x + arg(0) * viewRect_.w, viewRect_.y + arg(1) * viewRect_.h);
  } else if (v == "click-slice") {
    const std::map<std::string, int> axes{{"axial", 0}, {"coronal", 1}, {"sagittal", 2}};
    if (!axes.count(c.args[0])) throw Error("unknown slice '" + c.args[0] + "'");
    const SlicePlane& p = slicePlanes_[static_cast<std::size_t>(axes.at(c.args[0]))];
    const Vec3 w = worldAtPixel(p, arg(1) * p.width - 0.5, arg(2) * p.height - 0.5);
    for (int a = 0; a < 3; ++a)
      if (p.uWorld[a] != 0 || p.vWorld[a] != 0) crosshairWorld_[a] = w[a];
  } else if (v == "crosshair") {
    crosshairWorld_ = {arg(0), arg(1), arg(2)};
  } else if (v == "threshold") {
    settings_.threshold = arg(0);
    noteChange();
  } else if (v == "transparent") {  // on|off [FLOOR]
    settings_.transparentThreshold = c.args[0] == "on";
    if (c.args.size() > 1) settings_.transparentFloor = std::clamp(arg(1), 0.0, 0.99);
    noteChange();
  } else if (v == "atlas") {
    setAtlas(c.args[0], c.args[0] == options_.atlas ? options_.atlasLabels : "");
  } else if (v == "cluster") {  // click the table's row N (1 = the largest cluster)
    updateClusterTable();
    goToCluster(static_cast<std::size_t>(std::max(1.0, arg(0))) - 1);
  } else if (v == "step") {
    settings_.stepVoxels = std::clamp(arg(0), 0.05, 16.0);
    noteChange();
  } else if (v == "wait") {
    scriptWaitUntil_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(arg(0)));
  } else if (v == "screenshot") {
    captureWindow(c.args[0]);
  } else if (v == "save-view") {
    saveView(c.args[0]);
  } else if (v == "state") {
    writeState(c.args[0]);
  } else if (v == "quit") {
    quit_ = true;
  }
}

double ViewerApp::nextWakeSeconds() const {
  if (loading_ || scriptNext_ < script_.size() || (!script_.empty() && !quit_)) return 0.03;
  if (!settled() && worker_->idle()) return 0.03;     // a refinement is due soon
  if (movieJob_ && !movieJob_->finished) return 0.1;  // the export's progress bar
  if (playing_ && interpolate_) return 0.001;         // continuous time: the next frame when it can
  if (playing_ && session_ && session_->hasFunctional()) {
    const double speed = kSpeeds[speedIndex_];
    const double tr = session_->data().functional->repetitionTimeSeconds();
    if (speed > 0 && tr > 0)
      return std::clamp(tr / speed - secondsBetween(lastStep_, Clock::now()), 0.001, 0.5);
  }
  return 0.5;
}

int ViewerApp::run() {
  while (!glfwWindowShouldClose(window_) && !quit_) {
    const auto frameStart = Clock::now();
    // Draw only when something happened: input, a finished frame (the worker posts an empty
    // event), a playback step or a pending refinement. On a 2-core machine every window frame
    // drawn (and copied by the X server) is time taken from the ray caster.
    glfwWaitEventsTimeout(nextWakeSeconds());
    pollLoad();
    pollRenderWorker();
    advancePlayback();  // after the poll: the next time point goes out in this same frame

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
    runScript();  // after drawing, so a screenshot reads this frame
    glfwSwapBuffers(window_);
    // About 60 UI frames a second at most: the ray caster needs the cores more.
    std::this_thread::sleep_until(frameStart + std::chrono::milliseconds(16));
  }
  return exitStatus_;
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
