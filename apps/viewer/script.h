#pragma once
// `boldray view --script FILE`: a list of viewer actions, one per line, run in order once the
// viewer has settled after each (nothing loading, the newest full-resolution frame on screen).
// It drives the real window for tests and for reproducible screenshots.
//
//   load PATH | load-anat PATH | load-func PATH   open a file (a bad one shows its error)
//   drop PATH [PATH]        as files dropped on the window (the same handler)
//   mode structural|functional|combined           time N      play      pause
//   speed 1|2|5|10|max      playback speed: multiples of real time (the TR), or frame-bound
//   drag DX DY [left|right]                       wheel NOTCHES      reset-camera
//   click-view FX FY        pick in 3D at a fraction of the view's width and height
//   click-slice axial|coronal|sagittal FX FY      crosshair X Y Z (world mm)
//   threshold T             step S      wait SECONDS
//   time T                  a fraction (10.5) interpolates between time points
//   mip on|off              clip AZ EL OFFSET (a plane, as the panel sets it) | clip off
//   shading on|off          gradient shading of the anatomy
//   renderer fast|reference|gpu                   the backend (as the panel's control)
//   cutaway on|off          movie PATH turntable|time [FRAMES | FRAMES-PER-VOLUME]
//   screenshot PATH         the whole window as shown (glReadPixels)
//   save-view PATH          the 3D view at full resolution (the panel's screenshot button)
//   transparent on|off [FLOOR]                    a transparent threshold (and its floor)
//   atlas NAME|FILE|none    the cluster table's atlas      cluster N   click the table's row N
//   state PATH              the viewer's state as JSON      quit
// '#' starts a comment.

#include <string>
#include <vector>

namespace boldray::viewer {

struct ScriptCommand {
  std::string verb;
  std::vector<std::string> args;
  int line = 0;
};

/// Reads and checks a script; throws an Error naming the line on an unknown verb or a wrong
/// number of arguments.
std::vector<ScriptCommand> parseScript(const std::string& path);

/// Parses a number argument of `command`; throws an Error naming the line when it is not one.
double numberArg(const ScriptCommand& command, std::size_t index);

}  // namespace boldray::viewer
