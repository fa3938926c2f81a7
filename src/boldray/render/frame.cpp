#include "boldray/render/frame.h"

namespace boldray {

namespace {

/// Clamped to [0, 1] (NaN to 0), scaled to 255 and rounded half away from zero, as std::lround
/// would, without its library call, which WebAssembly makes for every channel of every frame
/// (3–4 ms of a 512² frame in the page). x + ½ is exact in double for x in [0, 255], so the
/// truncation is the rounding.
std::uint8_t channel8(float v) {
  const float x = (v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f) * 255.0f;
  return static_cast<std::uint8_t>(static_cast<int>(static_cast<double>(x) + 0.5));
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
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  out.resize(n * 4);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) out[i * 4 + c] = channel8(frame.rgba[i * 4 + c]);
    out[i * 4 + 3] = 255;
  }
}

}  // namespace boldray
