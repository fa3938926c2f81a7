#pragma once
// Movie export: frames become a PNG sequence (a folder), an MP4 (H.264) or an animated GIF, the
// latter two through Debian's ffmpeg. Frames go to a temporary folder beside the output; only
// a finished export is renamed to the final name, so an interrupted one (Ctrl-C included)
// leaves nothing half-written there.

#include <cstdint>
#include <functional>
#include <string>

#include "boldray/io/png.h"
#include "boldray/render/camera.h"
#include "boldray/render/frame.h"
#include "boldray/util/error.h"

namespace boldray::engine {

/// Thrown when SIGINT or SIGTERM stopped an export (nothing was left under its name).
struct Interrupted : Error {
  using Error::Error;
};

enum class MovieFormat { PngSequence, Mp4, Gif };

/// The format an output name asks for: .mp4, .gif, else a folder of PNGs.
MovieFormat movieFormatOf(const std::string& output);

class MovieWriter {
 public:
  /// Starts an export of `frameCount` frames at `fps` to `output`. Throws when ffmpeg is
  /// needed and missing.
  MovieWriter(std::string output, int frameCount, double fps);
  /// Removes the temporary frames unless `finish` succeeded.
  ~MovieWriter();
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;

  /// Adds the next frame; throws Error("interrupted") after SIGINT/SIGTERM.
  void add(const io::Rgb8Image& frame);
  /// Encodes (MP4, GIF) and moves the result to the final name.
  void finish();

 private:
  std::string output_, temp_;
  MovieFormat format_;
  int frameCount_, written_ = 0;
  double fps_;
  bool finished_ = false;
};

/// What a movie shows: one turn around the view, or the run from its first time point to its
/// last (with `framesPerVolume` − 1 interpolated frames between two time points).
struct MovieSpec {
  bool turntable = true;
  int frames = 72;  ///< turntable: frames in one turn
  int framesPerVolume = 1;
  double fps = 24;
};

/// Frames of the movie for a run of `timePoints`.
int movieFrameCount(const MovieSpec& spec, std::int64_t timePoints);

/// Makes the movie: frame i is drawn by `draw(camera, time, frame)` — the camera turned by
/// 360°·i/n (turntable) or the time i / framesPerVolume — and written; `afterFrame(done, total)`
/// follows each frame and may throw to cancel (nothing is then left under `output`).
void writeMovie(const MovieSpec& spec, const std::string& output, std::int64_t timePoints,
                const OrbitCamera& camera, int width, int height,
                const std::function<void(const OrbitCamera&, double, Frame&)>& draw,
                const std::function<void(int, int)>& afterFrame);

}  // namespace boldray::engine
