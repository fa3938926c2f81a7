#include "boldray/io/png.h"

#include <png.h>
#include <zlib.h>

#include <cmath>

#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"

namespace boldray::io {

namespace {

/// The pHYs chunk of `dpi` (pixels per metre, both axes) after IHDR, which libpng's simplified
/// writer does not take: 8 bytes of signature and IHDR's 25 come first.
void insertResolution(std::vector<std::uint8_t>& png, double dpi) {
  const auto perMetre = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
  std::vector<std::uint8_t> chunk{0, 0, 0, 9, 'p', 'H', 'Y', 's'};
  for (int axis = 0; axis < 2; ++axis)
    for (int shift = 24; shift >= 0; shift -= 8) chunk.push_back(std::uint8_t(perMetre >> shift));
  chunk.push_back(1);  // the unit: metres
  const auto crc = static_cast<std::uint32_t>(crc32(0, chunk.data() + 4, 13));
  for (int shift = 24; shift >= 0; shift -= 8) chunk.push_back(std::uint8_t(crc >> shift));
  png.insert(png.begin() + 33, chunk.begin(), chunk.end());
}

}  // namespace

void writePng(const std::string& path, const Rgb8Image& image, double dpi) {
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  info.width = static_cast<png_uint_32>(image.width);
  info.height = static_cast<png_uint_32>(image.height);
  info.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&info, nullptr, &size, 0, image.rgb.data(), 0, nullptr))
    throwFileError(path, "", std::string("PNG encoding failed: ") + info.message);
  std::vector<std::uint8_t> bytes(size);
  if (!png_image_write_to_memory(&info, bytes.data(), &size, 0, image.rgb.data(), 0, nullptr))
    throwFileError(path, "", std::string("PNG encoding failed: ") + info.message);
  bytes.resize(size);
  if (dpi > 0) insertResolution(bytes, dpi);
  writeFileAtomically(path, bytes);
}

Rgb8Image readPng(const std::string& path) {
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&info, path.c_str()))
    throwFileError(path, "", std::string("cannot read PNG: ") + info.message);
  info.format = PNG_FORMAT_RGB;
  Rgb8Image image;
  image.width = static_cast<int>(info.width);
  image.height = static_cast<int>(info.height);
  image.rgb.resize(PNG_IMAGE_SIZE(info));
  png_color black{0, 0, 0};
  if (!png_image_finish_read(&info, &black, image.rgb.data(), 0, nullptr))
    throwFileError(path, "", std::string("cannot decode PNG: ") + info.message);
  return image;
}

}  // namespace boldray::io
