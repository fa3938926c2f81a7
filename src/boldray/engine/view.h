#pragma once
// A view of a study: the camera that frames what is visible, and the ray-casting parameters,
// from ViewOptions (validated here, once, for every front end).

#include "boldray/engine/options.h"
#include "boldray/render/camera.h"
#include "boldray/render/framing.h"
#include "boldray/render/scene.h"

namespace boldray::engine {

class Study;

/// The render parameters and the camera of one view.
struct View {
  int width = 0, height = 0;
  OrbitCamera camera;
  RenderParams params;
};

/// The view `options` ask for in `mode`, framing what the study shows by default (its
/// `framedSphereWorld`: the head, not the grid). Throws Error for bad options (size, step,
/// clip planes, cutaway).
View makeView(const ViewOptions& options, const Study& study, const Scene& scene, RenderMode mode);

/// The orbit camera framing the sphere `framed` at `aspect`, turned, zoomed and panned
/// as `options` say (the viewer frames with this too, so its views reproduce on the CLI).
OrbitCamera framingCamera(const SphereWorld& framed, double aspect, const ViewOptions& options);

/// The ray-casting parameters of `options` in `mode`.
RenderParams renderParams(const ViewOptions& options, RenderMode mode);

}  // namespace boldray::engine
