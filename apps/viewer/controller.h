#pragma once
// The viewer's state and what can be done to it — what is loaded, mode, time, camera, crosshair,
// playback and the script's verbs — apart from the window. ViewerApp draws it and feeds it the
// mouse and keys; a test drives it with no window at all (tests/viewer/viewer_unit_test.cpp).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boldray/appearance/colormap.h"
#include "script.h"
#include "session.h"
#include "slices.h"
#include "view_state.h"

namespace boldray::viewer {

using Clock = std::chrono::steady_clock;

inline double secondsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Playback speeds: multiples of the acquisition rate (1 = real time at the file's TR);
/// 0 = as fast as frames come.
inline constexpr double kSpeeds[] = {1, 2, 5, 10, 0};
inline constexpr const char* kSpeedNames[] = {"real time (TR)", "2x", "5x", "10x",
                                              "as fast as possible"};
/// After the last change, this long without one: the view is refined to full size.
inline constexpr double kInteractiveSeconds = 0.25;
/// A script line waits at most this long for the viewer to settle.
inline constexpr double kSettleTimeoutSeconds = 120;

/// The 3D view's size: in framebuffer pixels (what is rendered) and in window points (what the
/// mouse moves in).
struct ViewSize {
  int widthPixels = 16, heightPixels = 16;
  double heightPoints = 16;
};

/// What the controller asks of the window around it: the actions that need its GL context, its
/// layout, its loader or its panel. ViewerApp implements it.
class ViewerWindow {
 public:
  virtual ~ViewerWindow() = default;
  /// Opens `path` as role 0 (whichever it looks like), 1 (an anatomy) or 2 (a functional run);
  /// the window's loader calls ViewerController::adopt when it has loaded.
  virtual void loadFile(const std::string& path, int role) = 0;
  /// As files dropped on the window.
  virtual void dropFiles(const std::vector<std::string>& paths) = 0;
  virtual bool loading() const = 0;
  /// Nothing loading and the newest full-resolution frame on screen.
  virtual bool settled() const = 0;
  virtual ViewSize viewSize() const = 0;
  /// Renders from now on with backend `name`.
  virtual void setRenderer(const std::string& name) = 0;
  /// The crosshair to the point of a slice at fractions of its width and height.
  virtual void clickSlice(SliceAxis axis, double fx, double fy) = 0;
  virtual void captureWindow(const std::string& path) = 0;  ///< the whole window as shown
  virtual void saveView(const std::string& path) = 0;       ///< the 3D view at full size
  /// A turntable or time-series movie; `count`: frames (turntable) or frames per volume.
  virtual void exportMovie(const std::string& path, bool turntable, std::optional<int> count) = 0;
  /// The 3D view as a figure (`boldray figure`; layout "": the view alone, as render draws it)
  /// with its colour bars, orientation labels and scale bar, PNG, SVG or PDF by the name.
  virtual void saveFigure(const std::string& path, const std::string& layout) = 0;
  virtual void writeState(const std::string& path) = 0;
  virtual void setAtlas(const std::string& nameOrFile) = 0;
  /// Selects row `row` of the cluster table (0: the largest) and moves the crosshair there.
  virtual void goToCluster(std::size_t row) = 0;
};

struct Playback {
  bool playing = false, loop = true, interpolate = false;
  int speedIndex = 0;  ///< into kSpeeds
  Clock::time_point lastStep{};
};

class ViewerController {
 public:
  /// Loads the colour maps (data/colormaps); throws an Error when there are none.
  explicit ViewerController(ViewerWindow& window);

  ViewerWindow& window() { return window_; }
  const std::vector<Colormap>& colormaps() const { return colormaps_; }

  // The state: the panel reads and edits it; after editing, noteChange().
  std::shared_ptr<Session> session;
  ViewSettings settings;
  CameraControl camera;
  Vec3 crosshairWorld;
  bool radiological = false;
  Playback playback;
  std::string status;              ///< the panel's status line
  Clock::time_point lastChange{};  ///< of anything the 3D view shows

  /// Shows `session` as `boldray render` would by default, keeping the mode where it can; the
  /// crosshair goes to the most active voxel.
  void adopt(std::shared_ptr<Session> session);
  void noteChange() { lastChange = Clock::now(); }
  /// The view's options as a scene file (`--save-scene`: `render --scene PATH` draws the view
  /// at the window's view size); an Error without data.
  void saveScene(const std::string& path);
  /// True for a short time after a change (reduced frames are drawn meanwhile).
  bool interacting(Clock::time_point now) const {
    return secondsBetween(lastChange, now) < kInteractiveSeconds;
  }

  /// Refused, with a status line, when the mode needs a functional run and there is none.
  void setMode(RenderMode mode);
  /// Shows another contrast, height threshold or extent of the loaded model (no fit again: the
  /// render worker redraws it) and its map. Throws an Error, changing nothing, for a contrast
  /// over an unknown regressor, a p, q or α outside (0, 1), or without a model.
  void showModel(const engine::ModelShown& shown);
  /// The layer list (`settings.layers`, 0 the bottom). Adds `text` (FILE[:key=value,…], as
  /// `--overlay`) on top, its file loaded and its keys checked now: an Error, changing nothing,
  /// for a bad file, key, colour map or label name.
  void addLayer(const std::string& text);
  /// Layer `index`'s keys replaced by `keys` (its file kept), checked as addLayer checks.
  void setLayerKeys(std::size_t index, const std::string& keys);
  void removeLayer(std::size_t index);
  /// Layer `index` moved `by` places up (toward the top, drawn over more) or down.
  void moveLayer(std::size_t index, int by);
  void showLayer(std::size_t index, bool visible);
  /// Time point `t` (clamped to the run); a fractional part interpolates to the next one.
  void setTime(double t);
  void resetCamera();
  void togglePlay(Clock::time_point now);
  /// The next time point when it is due (`newestFrameShown`: the last request is on screen, for
  /// the as-fast-as-possible speed). Returns whether the time changed.
  bool advancePlayback(Clock::time_point now, bool newestFrameShown);

  /// The camera of the view at its size.
  OrbitCamera viewCamera() const;
  /// The visible surface under fractions (fx, fy) of the view's width and height, if any.
  std::optional<Vec3> surfaceAt(double fx, double fy) const;
  /// The crosshair to the surface under (fx, fy), or a status line when there is none.
  void pick(double fx, double fy);
  /// The crosshair to `world` and the camera turned to look at it from outside.
  void lookAt(Vec3 world);
  void orbit(double dxPoints, double dyPoints);
  void pan(double dxPoints, double dyPoints);
  void zoom(double notches);

  // The script (`boldray view --script`).
  /// Runs `commands` from their first line (after any script before them).
  void setScript(std::vector<ScriptCommand> commands) {
    script_ = std::move(commands);
    scriptNext_ = 0;
  }
  /// Runs the script's next line once the window has settled (during playback, once nothing
  /// is loading); at the end, or on a failed line (printed), asks to quit.
  void stepScript(Clock::time_point now);
  /// True while the script has lines left or has not yet asked to quit.
  bool scriptPending() const { return !script_.empty() && !quit; }
  /// Runs one verb of the table (scriptVerbs()); throws an Error on a bad argument.
  void run(const ScriptCommand& command);
  /// The script waits until `when` before its next line.
  void waitUntil(Clock::time_point when) { scriptWaitUntil_ = when; }
  /// The script waits until the live run has `volumes` volumes in (or has ended).
  void waitForLive(std::size_t volumes) { scriptWaitVolumes_ = volumes; }

  // A live run (`view --follow`).
  /// The window applied the live run's newest volumes: the view follows the newest time point
  /// and the model map's scale unless the user has chosen a time (followLive off).
  void liveGrew();
  /// Whether the view shows the newest volume as it arrives (off once the user picks a time).
  bool followLive = true;
  bool quit = false;
  int exitStatus = 0;

 private:
  ViewerWindow& window_;
  std::vector<Colormap> colormaps_;
  std::vector<ScriptCommand> script_;
  std::size_t scriptNext_ = 0;
  Clock::time_point scriptWaitUntil_{};
  std::size_t scriptWaitVolumes_ = 0;
  /// Where liveGrew last put the crosshair (the model's peak): it follows while there.
  std::optional<Vec3> liveCrosshair_;
  Clock::time_point scriptSettleStart_{};
};

}  // namespace boldray::viewer
