#include "boldray/render/frame.h"

namespace boldray {

namespace {

/// Clamped to [0, 1] (NaN to 0), scaled to 255 and rounded half away from zero, as std::lround
/// would (equal for every float, checked exhaustively), in float operations alone: no library
/// call, which WebAssembly makes for every channel of every frame, and a loop that vectorizes.
/// x − trunc(x) is exact for x in [0, 255].
std::uint8_t channel8(float v) {
  const float x = (v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f) * 255.0f;
  const int whole = static_cast<int>(x);
  return static_cast<std::uint8_t>(whole + (x - static_cast<float>(whole) >= 0.5f ? 1 : 0));
}

}  // namespace

io::Rgb8Image toRgb8(const Frame& frame) {
  io::Rgb8Image image;
  image.width = frame.width;
  image.height = frame.height;
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  image.rgb.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) image.rgb[i * 3 + c] = channel8(frame.rgba[i * 4 + c]);
  return image;
}

void toOpaqueRgba8(const Frame& frame, std::vector<std::uint8_t>& out) {
  out.resize(frame.rgba.size());
  toOpaqueRgba8Rows(frame, 0, frame.height, out.data());
}

void toOpaqueRgba8Rows(const Frame& frame, int y0, int y1, std::uint8_t* out) {
  // Every channel in one contiguous loop (it vectorizes), then alpha made opaque.
  const std::size_t begin = std::size_t{4} * frame.width * y0;
  const std::size_t end = std::size_t{4} * frame.width * y1;
  const float* in = frame.rgba.data();
  for (std::size_t i = begin; i < end; ++i) out[i] = channel8(in[i]);
  for (std::size_t i = begin + 3; i < end; i += 4) out[i] = 255;
}

}  // namespace boldray
