#pragma once
// PNG encode/decode through libpng's simplified API.

#include <cstdint>
#include <string>
#include <vector>

namespace boldray::io {

/// An 8-bit RGB image, rows top to bottom.
struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes
};

/// Writes an RGB PNG atomically (temp file + rename); `dpi` > 0 is recorded as its resolution
/// (the pHYs chunk, which print layouts and journals' checks read).
void writePng(const std::string& path, const Rgb8Image& image, double dpi = 0);

/// Reads any PNG as 8-bit RGB (alpha composited on black).
Rgb8Image readPng(const std::string& path);

}  // namespace boldray::io
