#include "boldray/io/png.h"

#include <png.h>

#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"

namespace boldray::io {

void writePng(const std::string& path, const Rgb8Image& image) {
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
