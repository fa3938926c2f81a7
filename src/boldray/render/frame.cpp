#include "boldray/render/frame.h"

#include <algorithm>
#include <cmath>

namespace boldray {

namespace {

std::uint8_t channel8(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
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
