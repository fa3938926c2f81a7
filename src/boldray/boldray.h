#pragma once
// The public API of the boldray library (target boldray::boldray): include this, or the layer
// headers it names. docs/architecture.md says what each holds.
//
// clang-format off
//   boldray/engine/study.h     Study: load an anatomy + run, activity, scenes, picking, time courses
//   boldray/engine/options.h   LoadOptions, AppearanceOptions, ViewOptions (typed, validated once)
//   boldray/engine/view.h      makeView: the camera and ray-casting parameters of a view
//   boldray/engine/backends.h  makeRenderer(name), rendererNames(): backends by name
//   boldray/engine/movie.h     turntable and time-series movies (PNG frames, MP4, GIF)
//   boldray/engine/clusters.h  the cluster table of a picture, with atlas labels
//   boldray/engine/synth.h     the paper's datasets, synthesized
//   boldray/render/renderer.h  the backend interface (setScene, render)
//   boldray/io/png.h           PNG writing; boldray/io/nifti_reader.h the NIfTI reader
// clang-format on

#include "boldray/engine/backends.h"
#include "boldray/engine/clusters.h"
#include "boldray/engine/movie.h"
#include "boldray/engine/options.h"
#include "boldray/engine/study.h"
#include "boldray/engine/synth.h"
#include "boldray/engine/view.h"
#include "boldray/io/png.h"
#include "boldray/render/frame.h"
#include "boldray/render/renderer.h"

namespace boldray {

/// The library's version, "MAJOR.MINOR.PATCH".
const char* version();

}  // namespace boldray
