#pragma once
// The fast ray caster's inner loop, as plain data and one entry point. The kernel is compiled for
// several SIMD targets with Google Highway and picked at run time (AVX-512, AVX2, SSE4, NEON, …,
// scalar fallback). Lanes are rays: a packet is a block of nearby pixels (4×4 for 16 lanes),
// and each lane marches, skips empty macrocells and terminates on its own, so no lane computes
// a sample its ray does not take. (The first version had lanes = consecutive samples of one ray;
// it evaluated up to 16 samples past every entry into a visible cell and past termination, and
// ran 3.5–4× slower on the same scenes.)

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "boldray/render/camera.h"
#include "boldray/render/frame.h"
#include "boldray/render/scene.h"

namespace boldray::cpu {

/// Entries of the per-frame classification tables (nearest lookup; the reference interpolates).
inline constexpr int kLutEntries = 4096;

/// A layer's classification table: opacity (step-corrected) and opacity-weighted colour, as
/// 16-bit fractions of each channel's largest entry, two channels to a 32-bit word, so a sample
/// takes 2 gathers instead of 4. Entry = (word part / 65535) · scale: the error is at most
/// 1/131070 of the channel's peak, far below the 4096-entry table's own step.
/// The activity's table has a second half for negative activity (± display), so both signs
/// take one pair of gathers.
struct KernelLut {
  /// Entry i: words 2i (alpha | red << 16) and 2i + 1 (green | blue << 16), side by side, so
  /// that both gathers of a lookup read the same cache line.
  std::array<std::uint32_t, 4 * kLutEntries> words{};
  float scale[4] = {0, 0, 0, 0};  ///< peak of alpha, red, green, blue, each divided by 65535
  /// Every entry's green and blue words equal its red (a gray map): one gather brings all four.
  bool gray = false;
};

/// A volume as the kernel reads it.
struct KernelVolume {
  const float* voxels = nullptr;
  std::int32_t dims[3] = {0, 0, 0};
  Mat4 voxelFromWorld;
  /// Layout of `voxels`: linear (x fastest) or BrickedVolume's 8³ bricks stored 9³.
  bool bricked = false;
  std::int32_t bricks[2] = {0, 0};  ///< brick counts along x and y (bricked only)
  /// Bricked only: int16 voxels (value − compactOffset) instead of `voxels`; see BrickedVolume.
  const std::int16_t* compact = nullptr;
  float compactOffset = 0;
  /// The rays' box is this volume's grid, so every sample is inside it (no test per sample).
  bool fillsBox = false;
};

/// Empty-space skipping: which macrocells of the marching grid can contribute.
struct KernelSkipGrid {
  /// Per cell: kAnatomyVisible | kActivityVisible (combined), or 0/1 (one layer). Zero: skipped.
  const std::uint8_t* visible = nullptr;
  static constexpr std::uint8_t kAnatomyVisible = 1, kActivityVisible = 2;
  /// Also set on a visible cell whose neighbours (the 26 in the grid) carry the same visible
  /// bits: a lane there keeps those bits until it has moved a whole cell along some axis.
  static constexpr std::uint8_t kSameAround = 4;
  /// Set on a cell where some overlay layer can show (`overlayMask` says which).
  static constexpr std::uint8_t kOverlayVisible = 8;
  /// Combined mode, or any mode with overlays: the anatomy and the activity are sampled only in
  /// cells that carry their bit.
  bool activityMarked = false;
  /// With overlays: per cell, bit i set where overlay i can show (the same padding as
  /// `visible`). Null: every overlay is sampled wherever a lane samples.
  const std::uint8_t* overlayMask = nullptr;
  std::int32_t cells[3] = {0, 0, 0};
  std::int32_t cellVoxels = 8;
  /// Cells of 4³ of these (non-zero where any of them is): a ray in empty space jumps a
  /// coarse cell at a time instead of one fine cell per step. Null: one level.
  const KernelSkipGrid* coarse = nullptr;
};

/// Fine cells [box[0..2], box[3..5]] of a skip grid, bounds included; box[0] > box[3]: none.
using CellBox = std::array<std::int32_t, 6>;
inline constexpr CellBox kNoCells = {1, 1, 1, 0, 0, 0};
inline bool holdsCells(const CellBox& box) {
  return box[0] <= box[3];
}

/// The camera's rays in one volume's voxel space. An affine map takes the ray through pixel
/// (ndcX, ndcY), eye + t·(forward + ndcX·right + ndcY·up)/len, to origin + t·(its mapped
/// direction), so the eye and the three axes are mapped once a frame, not per ray; len is
/// √(1 + ndcX² + ndcY²), the axes being orthonormal.
struct RaysInVolume {
  Vec3 originVoxel, forwardVoxel, rightVoxel, upVoxel;
  /// The volume's voxel space is the box's (the anatomy in structural and combined mode, the run
  /// in functional mode): its lines are the box's.
  bool boxSpace = false;

  RaysInVolume() = default;
  RaysInVolume(const Mat4& voxelFromWorld, const Mat4& boxVoxelFromWorld, const CameraFrame& camera)
      : originVoxel(voxelFromWorld.transformPoint(camera.eyeWorld)),
        forwardVoxel(voxelFromWorld.transformVector(camera.forwardWorld)),
        rightVoxel(voxelFromWorld.transformVector(camera.rightWorld)),
        upVoxel(voxelFromWorld.transformVector(camera.upWorld)),
        boxSpace(voxelFromWorld.m == boxVoxelFromWorld.m) {}
};

/// One overlay layer as the kernel reads it (OverlayLayer): its volume, where the box's voxels
/// fall in it, and its classification.
struct KernelOverlay {
  KernelVolume volume;
  float fromBox[3][4] = {};  ///< the box's voxel space to the layer's
  LayerBlend blend = LayerBlend::Over;
  /// A map: its table and thresholds, as the activity's (±: negative values from the table's
  /// second half).
  const KernelLut* lut = nullptr;
  float threshold = 0, negativeThreshold = 0, magnitudeToLut = 0;
  /// Per cell of the map's own grid (`cellVoxels` voxels a side, cell c holding positions
  /// [c·s − 0.5, c·s + s − 0.5)): nonzero where it can show; null: not known. A packet none of
  /// whose lanes is in such a cell takes no sample of the map.
  const std::uint8_t* cellShows = nullptr;
  std::int32_t cellDims[3] = {};
  float inverseCellVoxels = 1;
  bool signedValues = false;
  /// Labels (no `lut`): per colour index, the step-corrected opacity and the colour weighted by
  /// it, four floats each; index 0 shows nothing.
  const float* labelTable = nullptr;
  std::int32_t labelEntries = 0;
};

/// Everything one frame needs, resolved to pointers and floats.
struct KernelScene {
  RenderMode mode = RenderMode::Structural;
  bool anatomyOn = false, functionalOn = false;
  KernelVolume anatomy;
  float windowMin = 0, windowMax = 0, windowToLut = 0;  ///< lut index = (v − min)·windowToLut
  const KernelLut* anatomyLut = nullptr;
  /// Gradient shading (as `shadingAt`): voxelFromWorld's linear part takes voxel gradients to
  /// world ones (transposed), ε is the flat-gradient floor.
  bool shading = false;
  float voxelFromWorldLinear[3][3] = {};
  float shadeEpsilon = 0;
  KernelVolume current, baseline, difference;  ///< difference.voxels may be null
  float threshold = 0, magnitudeToLut = 0;
  const KernelLut* functionalLut = nullptr;
  /// ± display: negative activity classified with its own threshold and with the second half
  /// of `functionalLut`; false: |activity| with the first half.
  bool signedActivity = false;
  float negativeThreshold = 0;
  /// Dual coding (FunctionalLayer::opacityMap): the map, the affine map from functional voxels
  /// to its voxels, its ramp, and what the opacity is made of in the kernel (the table then
  /// holds colours only: `colourLut`, opacity 1).
  KernelVolume opacityMap;  ///< voxels null: no dual coding
  float opacityFromFunctional[3][4] = {};
  float opacityLow = 0, opacityInvRange = 0, opacityScale = 0, stepRatio = 1;
  /// The hard thresholds and floor of a transparent threshold (fadeFloor 1: hard).
  float fadeFloor = 1, fadeThreshold = 0, fadeNegativeThreshold = 0, maxMagnitude = 1;
  const KernelLut* colourLut = nullptr;
  /// Show-through (Scene::showThroughMm, the anatomy with the run's activity or a map layer):
  /// the depth limit in mm; 0 off.
  float showThroughMm = 0;
  /// Bit i where overlay i is a map that can show (show-through looks for its activity).
  std::int32_t overlayMapBits = 0;
  /// The overlay layers, bottom first (Scene::overlays).
  std::array<KernelOverlay, kMaxOverlays> overlays{};
  int overlayCount = 0;
  /// Clip planes (as `clipSamples` reads them); null or none: nothing clipped.
  const RenderParams* clip = nullptr;
  const Grid* boxGrid = nullptr;  ///< rays are clipped to this box
  KernelSkipGrid skip;            ///< in `boxGrid`'s voxel space
  double stepMm = 1;
  float terminateAt = 0.99f;
  Rgb background;
  CameraFrame camera;
  /// The camera's rays in the box's, the anatomy's and the run's voxel spaces (setRays).
  RaysInVolume boxRays, anatomyRays, functionalRays;
  std::atomic<std::int64_t>* sampleCounter = nullptr;  ///< samples evaluated, summed per tile
  /// Measuring only: the packet ceiling. Every lane takes every sample of its ray in the box
  /// (no skipping, no early termination, no clipping), through the same sampling code.
  bool ceiling = false;

  /// Maps the camera's rays into each volume's voxel space, once a frame, after `camera`,
  /// `boxGrid`, `anatomy` and `current` are set.
  void setRays() {
    boxRays = RaysInVolume(boxGrid->voxelFromWorld, boxGrid->voxelFromWorld, camera);
    anatomyRays = RaysInVolume(anatomy.voxelFromWorld, boxGrid->voxelFromWorld, camera);
    functionalRays = RaysInVolume(current.voxelFromWorld, boxGrid->voxelFromWorld, camera);
  }
};

/// Whether the kernel's 32-bit gathers reach every voxel of `v`: element indices (float) or
/// byte offsets (int16 pairs) below 2³¹. Bricks add their apron (9³ stored per 8³), so an int16
/// anatomy of more than ~750 M voxels (about 910³) takes the reference path.
bool gathersReach(const KernelVolume& v);

/// Renders pixels [x0, x1) × [y0, y1) of `frame` (best SIMD target of this CPU). `reach`, when
/// given: a box of the skip grid's fine cells holding every cell that shows which these pixels'
/// rays can meet. Each ray then marches only the samples of its line that can lie in the box
/// (one voxel wider, for rounding): the others meet only empty cells and would add nothing.
void renderTile(const KernelScene& scene, int x0, int y0, int x1, int y1, Frame& frame,
                const CellBox* reach = nullptr);

/// Name of the SIMD target `renderTile` runs on (e.g. "AVX3", "AVX2").
const char* simdTargetName();

}  // namespace boldray::cpu
