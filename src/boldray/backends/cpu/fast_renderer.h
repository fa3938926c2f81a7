#pragma once
// Fast CPU ray caster: same pictures as the reference (within 2/255), many times faster.
//
// Supports: every mode, alignment, step and termination setting of the reference.
// How: SIMD over packets of rays, one per lane (Google Highway, runtime dispatch); image tiles
// over all cores (oneTBB); empty-space skipping with macrocell grids — the anatomy's ranges
// against the window, the activity's against the threshold — recomputed per frame from the
// per-cell ranges only (in combined mode each cell also says whether activity can show there,
// and the functional volumes are sampled only where it can); early ray termination; the
// activity sampled from current − baseline formed once per frame, or from the optional
// precomputed difference volumes; integer anatomy stored as int16 bricks (one 32-bit gather
// reads two voxels); classification tables of 16-bit channel pairs (2 gathers, not 4).
// State: told the scene once (setScene), it keeps its tables, its own bricks or cells when the
// scene brings none, the time point's current − baseline and the skip grids until a SceneChange
// says they are stale, so a frame with only a new camera prepares nothing.
// Not supported: volumes the kernel's 32-bit gathers cannot address (2³¹ voxels, or ~750 M for
// int16 bricks: `gathersReach`), and RGB anatomy (both take the reference path).

#include <memory>

#include "boldray/backends/cpu/fast_kernel.h"
#include "boldray/render/renderer.h"

namespace boldray::cpu {

class FastRenderer final : public Renderer {
 public:
  FastRenderer();
  ~FastRenderer() override;
  std::string_view name() const override { return "fast"; }
  void setScene(const Scene& scene, SceneChange changes) override;
  void render(const OrbitCamera& camera, const RenderParams& params, Frame& frame) override;

  /// Turns empty-space skipping off (for measuring what it buys).
  void setEmptySpaceSkipping(bool on) { skipping_ = on; }
  /// Activity per sample as trilinear(current) − trilinear(baseline), two samples (for
  /// measuring). Default: the renderer forms current − baseline once per frame (a pass over the
  /// functional voxels, ~0.1 ms) and samples that once — the paper's precomputed difference
  /// without its memory; a scene's own difference volume is used when it brings one.
  void setActivityPerSample(bool on) {
    activityPerSample_ = on;
    pending_ = SceneChange::All;
  }
  /// Anatomy layout: bricked (default, chosen by measurement) or linear.
  void setBrickedLayout(bool on) {
    bricked_ = on;
    pending_ = SceneChange::All;
  }
  /// Incremental playback (default on): when only the time point changed since the last frame
  /// and the view did not, only the tiles whose rays can meet activity visible at the old or the
  /// new time point are cast; the rest is the last frame's (bit-identical to a full render).
  void setIncrementalPlayback(bool on) { incremental_ = on; }
  /// Measuring only: the packet ceiling (KernelScene::ceiling) — the same packets, tiles,
  /// layout and sampling code with nothing skipped and nothing terminated early, so that
  /// lastFrameSamples() / time is the kernel's samples/s without divergence or skipping work.
  void setPacketCeiling(bool on) { ceiling_ = on; }
  /// Tiles (16×16 pixels) cast in the last frame.
  std::int64_t lastFrameTilesCast() const { return lastTilesCast_; }
  /// Samples evaluated in the last frame (after skipping and early termination).
  std::int64_t lastFrameSamples() const { return lastSamples_; }
  /// The SIMD target the kernel runs on here ("AVX3", "AVX2", …).
  static const char* simdTarget();

  /// Prepared data: tables, bricks, skip grids, the time point's activity (fast_renderer.cpp).
  struct Cache;

 private:
  std::unique_ptr<Cache> cache_;
  Scene scene_;
  SceneChange pending_ = SceneChange::All;
  bool skipping_ = true;
  bool bricked_ = true;
  bool activityPerSample_ = false;
  bool incremental_ = true;
  bool ceiling_ = false;
  std::int64_t lastSamples_ = 0, lastTilesCast_ = 0;
};

}  // namespace boldray::cpu
