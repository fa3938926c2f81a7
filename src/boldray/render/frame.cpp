#include "boldray/render/frame.h"

#include <algorithm>
#include <cmath>

namespace boldray {

io::Rgb8Image toRgb8(const Frame& frame) {
  io::Rgb8Image image;
  image.width = frame.width;
  image.height = frame.height;
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  image.rgb.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(frame.rgba[i * 4 + c], 0.0f, 1.0f);
      image.rgb[i * 3 + c] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
    }
  return image;
}

}  // namespace boldray
