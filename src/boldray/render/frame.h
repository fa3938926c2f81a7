#pragma once
// The frame buffer every backend writes: linear RGBA floats, rows top to bottom.

#include <cstdint>
#include <vector>

#include "boldray/io/png.h"

namespace boldray {

/// A rendered image. `rgba` holds width·height·4 floats: colour already composited over the
/// background, alpha = accumulated opacity of the ray.
struct Frame {
  int width = 0, height = 0;
  std::vector<float> rgba;

  Frame() = default;
  Frame(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0.0f) {}
  float* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  const float* pixel(int x, int y) const {
    return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4;
  }
};

/// 8-bit RGB of a frame: each channel clamped to [0, 1] and rounded.
io::Rgb8Image toRgb8(const Frame& frame);
/// The same colours as opaque RGBA8 (alpha 255), into `out` (resized): what a canvas shows.
void toOpaqueRgba8(const Frame& frame, std::vector<std::uint8_t>& out);
/// Rows [y0, y1) of the same, into `out`, which holds the whole frame's bytes (so that bands of
/// rows can be converted in parallel).
void toOpaqueRgba8Rows(const Frame& frame, int y0, int y1, std::uint8_t* out);

}  // namespace boldray
