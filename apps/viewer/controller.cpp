#include "controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "live_feed.h"

namespace boldray::viewer {
namespace {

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
  if (!(bestValue > 0)) return s.data().anatomy.grid.centreWorld();  // nothing active
  const auto& d = f.grid().dims;
  return f.grid().worldFromVoxel.transformPoint(
      {double(best % d[0]), double(best / d[0] % d[1]), double(best / (d[0] * d[1]))});
}

/// The world point of the largest value of a model's map; empty when it shows nothing.
std::optional<Vec3> modelPeakWorld(const engine::ModelPicture& model) {
  const Volume& map = model.map;
  std::int64_t best = -1;
  float bestValue = 0;
  for (std::size_t i = 0; i < map.voxels.size(); ++i)
    if (std::abs(map.voxels[i]) > bestValue)
      bestValue = std::abs(map.voxels[i]), best = std::int64_t(i);
  if (best < 0) return std::nullopt;
  const auto& d = map.grid.dims;
  return map.grid.worldFromVoxel.transformPoint(
      {double(best % d[0]), double(best / d[0] % d[1]), double(best / (d[0] * d[1]))});
}

bool onOff(const ScriptCommand& c, std::size_t i = 0) {
  if (c.args[i] != "on" && c.args[i] != "off") throw Error(c.verb + " takes on or off");
  return c.args[i] == "on";
}

template <typename T>
T choiceArg(const ScriptCommand& c, const std::map<std::string, T>& choices, const char* what,
            std::size_t i = 0) {
  const auto it = choices.find(c.args[i]);
  if (it == choices.end()) throw Error("unknown " + std::string(what) + " '" + c.args[i] + "'");
  return it->second;
}

Session& loaded(ViewerController& c, const ScriptCommand& command) {
  if (!c.session) throw Error(command.verb + ": nothing is loaded");
  return *c.session;
}

double arg(const ScriptCommand& c, std::size_t i) {
  return numberArg(c, i);
}

/// A script's layer number (1: the bottom of the list) as an index into it.
std::size_t layerArg(const ViewerController& c, const ScriptCommand& s) {
  const double n = numberArg(s, 0);
  if (!(n >= 1 && n <= double(c.settings.layers.size()) && n == std::floor(n)))
    throw Error(s.verb + ": no layer " + s.args[0] + " (" +
                std::to_string(c.settings.layers.size()) + " in the list)");
  return static_cast<std::size_t>(n) - 1;
}

model::HeightControl heightControlArg(const ScriptCommand& c) {
  using model::HeightControl;
  return choiceArg<HeightControl>(c,
                                  {{"z", HeightControl::Z},
                                   {"p", HeightControl::P},
                                   {"fdr", HeightControl::Fdr},
                                   {"bonferroni", HeightControl::Bonferroni}},
                                  "threshold (z, p, fdr, bonferroni)");
}

using C = ViewerController;
using S = ScriptCommand;

// The script's verbs: one row each, the only list of them (parseScript checks the argument
// counts from it; docs/cli.md points here).
const std::vector<ScriptVerb> kVerbs = {
    {"load", 1, 1,
     "load PATH: open a file, anatomy or run by its shape (a bad one shows its error)",
     [](C& c, const S& s) { c.window().loadFile(s.args[0], 0); }},
    {"load-anat", 1, 1, "load-anat PATH: open an anatomy",
     [](C& c, const S& s) { c.window().loadFile(s.args[0], 1); }},
    {"load-func", 1, 1, "load-func PATH: open a functional run over the anatomy",
     [](C& c, const S& s) { c.window().loadFile(s.args[0], 2); }},
    {"drop", 1, 2, "drop PATH [PATH]: as files dropped on the window",
     [](C& c, const S& s) { c.window().dropFiles(s.args); }},
    {"mode", 1, 1, "mode structural|functional|combined",
     [](C& c, const S& s) {
       c.setMode(choiceArg<RenderMode>(s,
                                       {{"structural", RenderMode::Structural},
                                        {"functional", RenderMode::Functional},
                                        {"combined", RenderMode::Combined}},
                                       "mode"));
     }},
    {"time", 1, 1, "time T: a time point; a fraction (10.5) interpolates between two",
     [](C& c, const S& s) {
       loaded(c, s);
       c.setTime(arg(s, 0));
     }},
    {"play", 0, 0, "play",
     [](C& c, const S&) {
       c.playback.playing = true;
       c.playback.lastStep = Clock::now();
     }},
    {"pause", 0, 0, "pause", [](C& c, const S&) { c.playback.playing = false; }},
    {"speed", 1, 1, "speed 1|2|5|10|max: multiples of real time (the TR), or frame-bound",
     [](C& c, const S& s) {
       c.playback.speedIndex =
           choiceArg<int>(s, {{"1", 0}, {"2", 1}, {"5", 2}, {"10", 3}, {"max", 4}}, "speed");
     }},
    {"drag", 2, 3, "drag DX DY [left|right]: orbit (left) or pan (right) by window points",
     [](C& c, const S& s) {
       if (s.args.size() > 2 && s.args[2] == "right")
         c.pan(arg(s, 0), arg(s, 1));
       else
         c.orbit(arg(s, 0), arg(s, 1));
     }},
    {"wheel", 1, 1, "wheel NOTCHES: zoom, 10 % a notch",
     [](C& c, const S& s) { c.zoom(arg(s, 0)); }},
    {"reset-camera", 0, 0, "reset-camera", [](C& c, const S&) { c.resetCamera(); }},
    {"click-view", 2, 2, "click-view FX FY: pick in 3D at fractions of the view's width, height",
     [](C& c, const S& s) {
       loaded(c, s);
       c.pick(arg(s, 0), arg(s, 1));
     }},
    {"click-slice", 3, 3, "click-slice axial|coronal|sagittal FX FY: the crosshair from a slice",
     [](C& c, const S& s) {
       const SliceAxis axis = choiceArg<SliceAxis>(s,
                                                   {{"axial", SliceAxis::Axial},
                                                    {"coronal", SliceAxis::Coronal},
                                                    {"sagittal", SliceAxis::Sagittal}},
                                                   "slice");
       c.window().clickSlice(axis, arg(s, 1), arg(s, 2));
     }},
    {"crosshair", 3, 3, "crosshair X Y Z: world mm",
     [](C& c, const S& s) {
       c.crosshairWorld = {arg(s, 0), arg(s, 1), arg(s, 2)};
     }},
    {"threshold", 1, 1, "threshold T: the activation's threshold",
     [](C& c, const S& s) {
       c.settings.threshold = arg(s, 0);
       c.noteChange();
     }},
    {"model-contrast", 1, 1, "model-contrast EXPR: the model's contrast shown (no fit again)",
     [](C& c, const S& s) {
       engine::ModelShown shown = c.settings.modelShown;
       shown.contrast = s.args[0];
       c.showModel(shown);
     }},
    {"model-threshold", 2, 2,
     "model-threshold z|p|fdr|bonferroni VALUE: the model's height threshold",
     [](C& c, const S& s) {
       engine::ModelShown shown = c.settings.modelShown;
       shown.height = {heightControlArg(s), arg(s, 1)};
       c.showModel(shown);
     }},
    {"model-extent", 1, 1, "model-extent K: the model's cluster extent in voxels (0: automatic)",
     [](C& c, const S& s) {
       engine::ModelShown shown = c.settings.modelShown;
       shown.extent = int(std::lround(arg(s, 0)));
       c.showModel(shown);
     }},
    {"layer-add", 1, 1, "layer-add FILE[:key=value,...]: an overlay layer on top (as --overlay)",
     [](C& c, const S& s) { c.addLayer(s.args[0]); }},
    {"layer-keys", 2, 2,
     "layer-keys N KEYS: layer N's keys (cmap=viridis,threshold=3.1; labels,outline)",
     [](C& c, const S& s) { c.setLayerKeys(layerArg(c, s), s.args[1]); }},
    {"layer-remove", 1, 1, "layer-remove N: remove layer N (1: the bottom)",
     [](C& c, const S& s) { c.removeLayer(layerArg(c, s)); }},
    {"layer-move", 2, 2,
     "layer-move N up|down: draw layer N over (up) or under (down) its neighbour",
     [](C& c, const S& s) {
       c.moveLayer(layerArg(c, s), choiceArg<int>(s, {{"up", 1}, {"down", -1}}, "direction", 1));
     }},
    {"layer-show", 2, 2, "layer-show N on|off: show or hide layer N",
     [](C& c, const S& s) { c.showLayer(layerArg(c, s), onOff(s, 1)); }},
    {"show-through", 1, 1, "show-through DEPTH_MM|off: activation seen through an opaque anatomy",
     [](C& c, const S& s) {
       c.settings.showThroughMm = s.args[0] == "off" ? 0.0 : std::clamp(arg(s, 0), 0.0, 1000.0);
       c.noteChange();
     }},
    {"transparent", 1, 2, "transparent on|off [FLOOR]: fade below the threshold (to FLOOR × it)",
     [](C& c, const S& s) {
       c.settings.transparentThreshold = onOff(s);
       if (s.args.size() > 1) c.settings.transparentFloor = std::clamp(arg(s, 1), 0.0, 0.99);
       c.noteChange();
     }},
    {"step", 1, 1, "step S: the ray step in voxels",
     [](C& c, const S& s) {
       c.settings.stepVoxels = std::clamp(arg(s, 0), 0.05, 16.0);
       c.noteChange();
     }},
    {"mip", 1, 1, "mip on|off: maximum-intensity projection of the activity",
     [](C& c, const S& s) {
       c.settings.maximumProjection = onOff(s);
       c.noteChange();
     }},
    {"cutaway", 1, 1, "cutaway on|off: the anatomy's octant towards the camera removed",
     [](C& c, const S& s) {
       c.settings.cutaway = onOff(s);
       c.noteChange();
     }},
    {"shading", 1, 1, "shading on|off: gradient shading of the anatomy",
     [](C& c, const S& s) {
       c.settings.shading = onOff(s);
       c.noteChange();
     }},
    {"clip", 1, 3, "clip AZ EL OFFSET | clip off: a plane as the panel sets it, or none",
     [](C& c, const S& s) {
       auto& planes = c.settings.clipPlanes;
       if (s.args[0] == "off") {
         for (ViewClipPlane& p : planes) p.enabled = false;
       } else {
         if (s.args.size() != 3) throw Error("clip takes AZIMUTH ELEVATION OFFSET, or off");
         const auto free = std::find_if(planes.begin(), planes.end(),
                                        [](const ViewClipPlane& p) { return !p.enabled; });
         if (free == planes.end()) throw Error("clip: 3 planes already");
         *free = {true, arg(s, 0), arg(s, 1), arg(s, 2)};
       }
       c.noteChange();
     }},
    {"renderer", 1, 1, "renderer fast|reference|gpu: the backend, as the panel's control",
     [](C& c, const S& s) { c.window().setRenderer(s.args[0]); }},
    {"movie", 2, 3, "movie PATH turntable|time [FRAMES | FRAMES-PER-VOLUME]",
     [](C& c, const S& s) {
       if (s.args[1] != "turntable" && s.args[1] != "time")
         throw Error("movie KIND is turntable or time, not '" + s.args[1] + "'");
       std::optional<int> count;
       if (s.args.size() > 2) count = static_cast<int>(arg(s, 2));
       c.window().exportMovie(s.args[0], s.args[1] == "turntable", count);
     }},
    {"screenshot", 1, 1, "screenshot PATH: the whole window as shown",
     [](C& c, const S& s) { c.window().captureWindow(s.args[0]); }},
    {"save-view", 1, 1, "save-view PATH: the 3D view at full resolution (the panel's button)",
     [](C& c, const S& s) { c.window().saveView(s.args[0]); }},
    {"save-figure", 1, 2,
     "save-figure PATH [LAYOUT]: the 3D view with colour bars, orientation labels and a scale "
     "bar (PNG, SVG or PDF); LAYOUT lateral-medial|left-right|four|row:AZ,EL;... as figure's",
     [](C& c, const S& s) {
       c.window().saveFigure(s.args[0], s.args.size() > 1 ? s.args[1] : "");
     }},
    {"save-scene", 1, 1,
     "save-scene PATH: the view's options as a scene file (render --scene PATH draws it)",
     [](C& c, const S& s) { c.saveScene(s.args[0]); }},
    {"atlas", 1, 1, "atlas NAME|FILE|none: the cluster table's atlas",
     [](C& c, const S& s) { c.window().setAtlas(s.args[0]); }},
    {"cluster", 1, 1, "cluster N: click the cluster table's row N (1: the largest)",
     [](C& c, const S& s) {
       c.window().goToCluster(static_cast<std::size_t>(std::max(1.0, arg(s, 0))) - 1);
     }},
    {"wait", 1, 1, "wait SECONDS",
     [](C& c, const S& s) {
       c.waitUntil(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(arg(s, 0))));
     }},
    {"wait-live", 1, 1,
     "wait-live N: wait until the live run (view --follow) has N volumes in, or has ended",
     [](C& c, const S& s) {
       if (!c.session || !c.session->live) throw Error("wait-live: no live run (view --follow)");
       c.waitForLive(static_cast<std::size_t>(std::max(0.0, arg(s, 0))));
     }},
    {"state", 1, 1, "state PATH: the viewer's state as JSON",
     [](C& c, const S& s) { c.window().writeState(s.args[0]); }},
    {"quit", 0, 0, "quit", [](C& c, const S&) { c.quit = true; }},
};

}  // namespace

const std::vector<ScriptVerb>& scriptVerbs() {
  return kVerbs;
}

ViewerController::ViewerController(ViewerWindow& window) : window_(window) {
  for (const std::string& name : availableColormaps()) colormaps_.push_back(loadColormap(name));
  if (colormaps_.empty()) throw Error("no colour maps found (data/colormaps)");
}

void ViewerController::saveScene(const std::string& path) {
  if (!session) throw Error("save-scene: nothing to save, no data loaded");
  const ViewSize size = window().viewSize();
  frontend::writeScene(
      path, session->load,
      pictureOptions(*session, settings, camera, colormaps_, size.widthPixels, size.heightPixels),
      {});
  status = "saved the scene to " + path;
}

void ViewerController::adopt(std::shared_ptr<Session> s) {
  const bool first = !session;
  session = std::move(s);
  const RenderMode mode = settings.mode;
  const std::vector<ViewLayer> layers = settings.layers;  // the layers stay over a new study
  const double showThrough = settings.showThroughMm;
  settings = defaultSettings(*session, colormaps_);
  settings.layers = layers;
  settings.showThroughMm = showThrough;
  if (!first && (mode == RenderMode::Structural || session->hasFunctional())) settings.mode = mode;
  crosshairWorld = mostActiveWorld(*session);
  char text[160];
  std::snprintf(text, sizeof text, "loaded in %.2f s", session->loadSeconds);
  status = text;
  noteChange();
}

namespace {

/// The layer `text` parses to, its file loaded (once, by the study) and its keys tried on it.
engine::OverlayOptions checkedLayer(Session* session, const std::string& text) {
  if (!session) throw Error("layer " + text + ": nothing is loaded");
  const engine::OverlayOptions o = engine::parseOverlay(text);
  Warnings warnings;
  engine::OverlayResources trial;
  engine::makeOverlayLayer(o, session->study->overlayData(o, warnings), trial);
  return o;
}

}  // namespace

void ViewerController::addLayer(const std::string& text) {
  if (settings.layers.size() >= static_cast<std::size_t>(kMaxOverlays))
    throw Error("layer " + text + ": at most " + std::to_string(kMaxOverlays) + " layers");
  settings.layers.push_back({checkedLayer(session.get(), text), true});
  noteChange();
}

void ViewerController::setLayerKeys(std::size_t index, const std::string& keys) {
  if (index >= settings.layers.size()) throw Error("no layer " + std::to_string(index + 1));
  ViewLayer& layer = settings.layers[index];
  layer.options =
      checkedLayer(session.get(), layer.options.path + (keys.empty() ? "" : ":" + keys));
  noteChange();
}

void ViewerController::removeLayer(std::size_t index) {
  if (index >= settings.layers.size()) throw Error("no layer " + std::to_string(index + 1));
  settings.layers.erase(settings.layers.begin() + static_cast<std::ptrdiff_t>(index));
  noteChange();
}

void ViewerController::moveLayer(std::size_t index, int by) {
  if (index >= settings.layers.size()) throw Error("no layer " + std::to_string(index + 1));
  const auto to = static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(index) + by, 0,
                                 static_cast<std::ptrdiff_t>(settings.layers.size()) - 1));
  std::swap(settings.layers[index], settings.layers[to]);
  noteChange();
}

void ViewerController::showLayer(std::size_t index, bool visible) {
  if (index >= settings.layers.size()) throw Error("no layer " + std::to_string(index + 1));
  settings.layers[index].visible = visible;
  noteChange();
}

void ViewerController::showModel(const engine::ModelShown& shown) {
  const std::shared_ptr<const engine::ModelPicture> model =
      session ? session->study->sharedModel() : nullptr;
  if (!model) throw Error("the study has no model (load a run with its events and --glm)");
  if (!shown.contrast.empty()) model::contrastWeights(shown.contrast, model->result->design);
  const model::HeightThreshold& h = shown.height;
  if (!std::isfinite(h.value) ||
      (h.control != model::HeightControl::Z && !(h.value > 0 && h.value < 1)))
    throw Error("the model's threshold " + model::heightThresholdText(h) +
                ": a p, q or alpha is a probability in (0, 1)");
  if (shown.extent < 0) throw Error("the model's cluster extent is negative");
  settings.modelShown = shown;
  settings.modelMap = true;
  noteChange();
}

void ViewerController::setMode(RenderMode mode) {
  if (mode != RenderMode::Structural && session && !session->hasFunctional()) {
    status = "the functional and combined modes need a functional run";
    return;
  }
  settings.mode = mode;
  noteChange();
}

void ViewerController::liveGrew() {
  if (!session || !session->hasFunctional()) return;
  if (followLive) {
    settings.time = session->timePoints() - 1;
    // The map's scale as `render --follow` draws it: full colour at its 99.95th percentile,
    // opacity full at twice the smallest z shown (the load's were an empty map's).
    settings.maxMagnitude = session->study->activityScale().maxMagnitude;
    if (const auto model = session->study->sharedModel(); model && std::isfinite(model->zCutoff))
      settings.opacityHigh = 2 * model->zCutoff;
  }
  // The crosshair follows the model's peak until the user puts it elsewhere.
  if (!liveCrosshair_ || crosshairWorld == *liveCrosshair_)
    if (const auto model = session->study->sharedModel())
      if (const std::optional<Vec3> peak = modelPeakWorld(*model)) {
        crosshairWorld = *peak;
        liveCrosshair_ = *peak;
      }
}

void ViewerController::setTime(double t) {
  if (!session || !session->hasFunctional()) return;
  const std::int64_t last = session->timePoints() - 1;
  const double whole = std::floor(t);
  settings.time = static_cast<std::int64_t>(std::clamp(whole, 0.0, double(last)));
  settings.timeFraction = t > whole && whole >= 0 && settings.time < last ? t - whole : 0;
  settings.modelMap = false;  // a time point asked for: the run at it
  noteChange();
}

void ViewerController::resetCamera() {
  camera = CameraControl{};
  noteChange();
}

void ViewerController::togglePlay(Clock::time_point now) {
  playback.playing = !playback.playing;
  playback.lastStep = now;
}

bool ViewerController::advancePlayback(Clock::time_point now, bool newestFrameShown) {
  Playback& p = playback;
  if (!p.playing || !session || session->timePoints() < 2) return false;
  const double speed = kSpeeds[p.speedIndex];
  const double tr = session->data().functional->repetitionTimeSeconds();
  if (p.interpolate && speed > 0 && tr > 0) {
    // Smooth playback: time moves on continuously, frames between time points interpolated.
    const double shown = double(settings.time) + settings.timeFraction +
                         secondsBetween(p.lastStep, now) * speed / tr;
    p.lastStep = now;
    const double end = double(session->timePoints() - 1);
    const double t = shown > end ? (p.loop ? std::fmod(shown, end) : end) : shown;
    if (shown > end && !p.loop) p.playing = false;
    settings.time = static_cast<std::int64_t>(std::floor(t));
    settings.timeFraction = t - std::floor(t);
    settings.modelMap = false;
    noteChange();
    return true;
  }
  // As fast as possible: the next time point once the last one is on screen.
  const bool due =
      speed == 0 || tr <= 0 ? newestFrameShown : secondsBetween(p.lastStep, now) >= tr / speed;
  if (!due) return false;
  p.lastStep = now;
  std::int64_t next = settings.time + 1;
  if (next >= session->timePoints()) {
    if (!p.loop) {
      p.playing = false;
      return false;
    }
    next = 0;
  }
  setTime(double(next));
  return true;
}

OrbitCamera ViewerController::viewCamera() const {
  const ViewSize size = window_.viewSize();
  return orbitCamera(camera, session->study->framedSphereWorld(), size.widthPixels,
                     size.heightPixels);
}

std::optional<Vec3> ViewerController::surfaceAt(double fx, double fy) const {
  if (!session) return std::nullopt;
  const ViewSize size = window_.viewSize();
  const CameraFrame frame = cameraFrame(viewCamera(), size.widthPixels, size.heightPixels);
  const Ray ray = frame.rayThroughPixel(fx * size.widthPixels, fy * size.heightPixels);
  // The picture's own scene, mode and clip planes: the surface the user clicked.
  const auto clustered = session->clustered();
  return session->study->pick(pickingScene(*session, settings, colormaps_),
                              renderParamsFor(*session, settings), ray, shownTimePoint(settings),
                              clustered.get());
}

void ViewerController::pick(double fx, double fy) {
  if (!session) return;
  if (const auto hit = surfaceAt(fx, fy))
    crosshairWorld = *hit;
  else
    status = "nothing visible under the cursor";
}

void ViewerController::lookAt(Vec3 world) {
  crosshairWorld = world;
  // The eye on the line from the framed centre through the point (camera.h: toEye =
  // (sin az cos el, cos az cos el, sin el)).
  const Vec3 d = world - session->study->framedSphereWorld().centreWorld;
  if (length(d) > 1e-6) {
    constexpr double kDegrees = 180 / 3.14159265358979323846;
    camera.azimuthDeg = std::atan2(d.x, d.y) * kDegrees;
    camera.elevationDeg = std::clamp(std::asin(d.z / length(d)) * kDegrees, -89.0, 89.0);
    camera.panRightMm = camera.panUpMm = 0;
  }
  noteChange();
}

void ViewerController::orbit(double dxPoints, double dyPoints) {
  orbitByDrag(camera, dxPoints, dyPoints);
  noteChange();
}

void ViewerController::pan(double dxPoints, double dyPoints) {
  if (!session) return;
  panByDrag(camera, viewCamera(), static_cast<int>(window_.viewSize().heightPoints), dxPoints,
            dyPoints);
  noteChange();
}

void ViewerController::zoom(double notches) {
  zoomByWheel(camera, notches);
  noteChange();
}

void ViewerController::run(const ScriptCommand& command) {
  const ScriptVerb* verb = findScriptVerb(command.verb);
  if (!verb) throw Error("unknown action '" + command.verb + "'");
  verb->run(*this, command);
}

void ViewerController::stepScript(Clock::time_point now) {
  if (scriptNext_ >= script_.size()) {
    if (!script_.empty() && window_.settled()) quit = true;  // a script ends the session
    return;
  }
  if (now < scriptWaitUntil_) return;
  if (scriptWaitVolumes_ > 0) {
    const LiveFeed* feed = session ? session->feed.get() : nullptr;
    if (feed && feed->volumes().size() < scriptWaitVolumes_ && !feed->ended()) return;
    if (!feed && session && session->live) return;  // the window makes the feed
    scriptWaitVolumes_ = 0;
  }
  // Playback never settles, so a playing script goes on without waiting for the frame; but never
  // during a load, whose study the next line may need.
  if (window_.loading() || (!window_.settled() && !playback.playing)) {
    if (scriptSettleStart_ == Clock::time_point{}) scriptSettleStart_ = now;
    if (secondsBetween(scriptSettleStart_, now) > kSettleTimeoutSeconds) {
      std::fprintf(stderr, "boldray view: the script timed out waiting for a frame\n");
      exitStatus = 1;
      quit = true;
    }
    return;
  }
  scriptSettleStart_ = {};
  const ScriptCommand& c = script_[scriptNext_++];
  try {
    run(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray view: script line %d: %s\n", c.line, e.what());
    exitStatus = 1;
    quit = true;
  }
}

}  // namespace boldray::viewer
