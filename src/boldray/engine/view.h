#pragma once
// A view of a study: the camera that frames what is visible, and the ray-casting parameters,
// from ViewOptions (validated here, once, for every front end).

#include "boldray/engine/options.h"
#include "boldray/render/camera.h"
#include "boldray/render/scene.h"

namespace boldray::engine {

class Study;

/// The render parameters and the camera of one view.
struct View {
  int width = 0, height = 0;
  OrbitCamera camera;
  RenderParams params;
};

/// The view `options` ask for in `mode`, framing what `scene` shows of `study` (the anatomy
/// inside the window, or the visible activity in functional mode; MRIcroGL and NiiVue frame
/// the head, not the grid). Throws Error for bad options (clip planes, cutaway).
View makeView(const ViewOptions& options, const Study& study, const Scene& scene, RenderMode mode);

/// The orbit camera framing `framed` at `aspect`, turned and zoomed as `options`
/// say (the viewer frames with this too, so its views reproduce on the CLI).
OrbitCamera framingCamera(const Grid& framed, double aspect, const ViewOptions& options);

/// The ray-casting parameters of `options` in `mode`.
RenderParams renderParams(const ViewOptions& options, RenderMode mode);

}  // namespace boldray::engine
