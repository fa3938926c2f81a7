#pragma once
// The backend interface (ChameleonRT's RenderBackend: set_scene once, then render): a backend
// is told the scene and then what changed, keeps its own prepared data (bricks, skip grids,
// tables, textures), and renders either into a CPU Frame or — a GPU backend — into a target the
// caller presents without a round trip. Backends are made by name (engine/backends.h).

#include <cstdint>
#include <string_view>

#include "boldray/render/camera.h"
#include "boldray/render/frame.h"
#include "boldray/render/scene.h"

namespace boldray {

/// What differs from the scene a backend was last told (bits; the camera and RenderParams come
/// with every render and need no flag).
enum class SceneChange : std::uint8_t {
  None = 0,
  Appearance = 1,  ///< windows, thresholds, colour maps, opacities, shading, projection
  TimePoint = 2,   ///< the functional layer's current, difference and activity cells
  Data = 4,        ///< volumes or their cells replaced (a new study, a resampled anatomy)
  All = 7,
};
constexpr SceneChange operator|(SceneChange a, SceneChange b) {
  return static_cast<SceneChange>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
constexpr bool any(SceneChange set, SceneChange bits) {
  return (static_cast<std::uint8_t>(set) & static_cast<std::uint8_t>(bits)) != 0;
}

/// A GPU render target: a framebuffer of the caller's GL context (0: the default one).
struct GpuTarget {
  unsigned framebuffer = 0;
  int width = 0, height = 0;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  /// The name it is registered under ("reference", "fast", …).
  virtual std::string_view name() const = 0;
  /// Tells the backend what to draw. The scene's pointers must stay valid, and the data they
  /// point to unchanged, until the next call; `changes` says what differs from the scene of the
  /// last call (the first call is taken as All).
  virtual void setScene(const Scene& scene, SceneChange changes) = 0;
  /// Renders the scene last set, seen by `camera`, into `frame` (its size chosen by the caller).
  virtual void render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) = 0;
  /// True for a backend that can draw into a GpuTarget of the calling thread's context.
  virtual bool rendersToGpuTarget() const { return false; }
  /// Renders into `target` with no readback (only where `rendersToGpuTarget()`).
  virtual void render(const OrbitCamera& camera, const RenderParams& params, GpuTarget& target);

  /// One picture of `scene` from nothing (tests, one-shot commands): setScene(All) + render.
  void renderScene(const Scene& scene, const OrbitCamera& camera, const RenderParams& params,
                   Frame& frame) {
    setScene(scene, SceneChange::All);
    render(camera, params, frame);
  }
};

}  // namespace boldray
