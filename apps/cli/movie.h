#pragma once
// Movie export: frames become a PNG sequence (a folder), an MP4 (H.264) or an animated GIF, the
// latter two through Debian's ffmpeg. Frames go to a temporary folder beside the output; only
// a finished export is renamed to the final name, so an interrupted one (Ctrl-C included)
// leaves nothing half-written there.

#include <string>

#include "boldray/io/png.h"

namespace boldray::cli {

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

}  // namespace boldray::cli
