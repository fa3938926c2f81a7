#pragma once
// GPU ray caster (OpenGL 4.5 core; the same GLSL runs on WebGL2): the reference renderer's
// pipeline per fragment (shaders/raycast.frag.glsl), within 2/255 of its pictures.
//
// Data on the GPU: the anatomy as one 3D texture in its own type (R16I or R32F), its RGB
// channels as RGBA8, the macrocell ranges as RG32F for empty-space skipping, the opacity table
// and colour maps as small 2D textures. The run: every time point the scene names by a
// `residentKey` stays resident up to the memory budget (a time-point switch then binds a
// texture and uploads nothing); a fractional time blends its two resident neighbours per sample
// where the scene names them; anything else streams into one reused texture. A window or threshold
// move changes uniforms only. Contexts: headless (its own EGL context, made current for each call
// on the calling thread), or the caller's current context (a window), which can also be drawn into
// with no readback.

#include <cstdint>
#include <memory>

#include "boldray/backends/gl/gl_context.h"
#include "boldray/render/renderer.h"

namespace boldray::gl {

class Program;

class GlRenderer final : public Renderer {
 public:
  /// With a headless context of its own; throws Error when none can be made.
  static std::unique_ptr<GlRenderer> makeHeadless();
  /// In the context current on this thread (the viewer's window); every later call must come
  /// with that context current.
  static std::unique_ptr<GlRenderer> inCurrentContext();
  ~GlRenderer() override;

  std::string_view name() const override { return "gpu"; }
  void setScene(const Scene& scene, SceneChange changes) override;
  void render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) override;
  bool rendersToGpuTarget() const override { return true; }
  void render(const OrbitCamera& camera, const RenderParams& params, GpuTarget& target) override;

  /// Renders into the backend's own framebuffer and waits for the GPU to finish, reading
  /// nothing back: what a window would show, as the benchmark times it.
  void renderOffscreen(const OrbitCamera& camera, const RenderParams& params, int width,
                       int height);

  /// The context's vendor, renderer and version.
  const GlInfo& info() const { return info_; }
  /// GPU memory the time points kept resident may use (default 2 GiB); the anatomy and tables
  /// come on top.
  void setResidentBudgetBytes(std::int64_t bytes) { residentBudget_ = bytes; }
  /// Bytes of texture memory held now (anatomy, tables, resident and streamed time points).
  std::int64_t textureBytes() const;
  /// Bytes uploaded for the last frame (0 for a time-point switch that only binds).
  std::int64_t lastFrameUploadBytes() const { return lastUpload_; }
  /// Milliseconds the last frame spent preparing its data before drawing (a time-point switch:
  /// binding a resident texture, or streaming one).
  double lastFramePrepareMs() const { return lastPrepareMs_; }
  /// Turns empty-space skipping off (for measuring what it buys).
  void setEmptySpaceSkipping(bool on) { skipping_ = on; }

  struct State;  // GL objects (gl_renderer.cpp)

 private:
  explicit GlRenderer(std::unique_ptr<HeadlessContext> context);
  void prepare();
  void selectTimePoint();
  void bindOwnTarget(int width, int height);
  void draw(const OrbitCamera& camera, const RenderParams& params, int width, int height);
  // The shader's uniforms and textures, by layer.
  void setRayUniforms(Program& program, const OrbitCamera& camera, const RenderParams& params,
                      int width, int height);
  void setAnatomyUniforms(Program& program);
  void setFunctionalUniforms(Program& program);
  /// Uploads the overlay layers' volumes (stacked) and colours when they changed.
  void prepareOverlays();
  void setOverlayUniforms(Program& program);

  std::unique_ptr<HeadlessContext> context_;  // null: the caller's context
  std::unique_ptr<State> state_;
  GlInfo info_;
  Scene scene_;
  SceneChange pending_ = SceneChange::All;
  std::int64_t residentBudget_ = std::int64_t{2} << 30;
  std::int64_t lastUpload_ = 0;
  double lastPrepareMs_ = 0;
  bool skipping_ = true;
};

}  // namespace boldray::gl
