#include "boldray/backends/gl/gl_textures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "boldray/util/error.h"

namespace boldray::gl {
namespace {

std::array<int, 3> textureDims(const std::array<std::int64_t, 3>& dims, const char* what) {
  GLint limit = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &limit);
  for (const std::int64_t d : dims)
    if (d < 1 || d > limit)
      throw Error(std::string("--renderer gpu: ") + what + " is " + std::to_string(dims[0]) + "×" +
                  std::to_string(dims[1]) + "×" + std::to_string(dims[2]) +
                  " voxels; this GPU's 3D textures hold at most " + std::to_string(limit) +
                  " per axis (use --renderer fast)");
  return {static_cast<int>(dims[0]), static_cast<int>(dims[1]), static_cast<int>(dims[2])};
}

/// A new 3D texture with storage for `dims` in `format`, sampled only with texelFetch (nearest,
/// no mipmaps: a texture with the default mipmap filter would be incomplete and read as 0).
Texture allocate3D(GLenum format, const std::array<int, 3>& dims, const char* what) {
  GLuint id = 0;
  glGenTextures(1, &id);
  Texture texture(id);
  glBindTexture(GL_TEXTURE_3D, id);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexStorage3D(GL_TEXTURE_3D, 1, format, dims[0], dims[1], dims[2]);
  checkGlError(what);
  return texture;
}

Texture allocate2D(GLenum format, int width, int height) {
  GLuint id = 0;
  glGenTextures(1, &id);
  Texture texture(id);
  glBindTexture(GL_TEXTURE_2D, id);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexStorage2D(GL_TEXTURE_2D, 1, format, width, height);
  return texture;
}

constexpr std::int64_t kSlabSlices = 8;

/// Calls `slab(k0, slices, values)` with the float values of `slices` whole slices from k0, x
/// fastest, whichever way `volume` holds them.
template <typename F>
void forEachSlab(const Volume& volume, F&& slab) {
  const auto& d = volume.grid.dims;
  const auto slice = static_cast<std::size_t>(d[0] * d[1]);
  std::vector<float> values;
  for (std::int64_t k0 = 0; k0 < d[2]; k0 += kSlabSlices) {
    const std::int64_t slices = std::min(kSlabSlices, d[2] - k0);
    if (!volume.isBricked()) {
      slab(k0, slices, volume.voxels.data() + slice * static_cast<std::size_t>(k0));
      continue;
    }
    values.resize(slice * static_cast<std::size_t>(slices));
    for (std::int64_t k = 0; k < slices; ++k)
      for (std::int64_t j = 0; j < d[1]; ++j)
        volume.brickedRow(j, k0 + k,
                          values.data() + slice * static_cast<std::size_t>(k) +
                              static_cast<std::size_t>(j * d[0]));
    slab(k0, slices, values.data());
  }
}

/// The offset that puts every voxel of `volume` into int16 exactly, when one exists.
bool integerOffset(const Volume& volume, float& offset) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  bool integral = true;
  forEachVoxelValue(volume, [&](float v) {
    if (!(v == std::floor(v)) || std::isinf(v)) integral = false;  // NaN fails too
    low = std::min(low, double(v));
    high = std::max(high, double(v));
  });
  if (!integral || !(high - low <= 65535.0)) return false;
  offset = static_cast<float>(low + 32768.0);
  return true;
}

}  // namespace

VolumeTexture uploadAnatomy(const Volume& volume, const char* what) {
  VolumeTexture t;
  t.dims = textureDims(volume.grid.dims, what);
  t.integer = integerOffset(volume, t.offset);
  t.texture = allocate3D(t.integer ? GL_R16I : GL_R32F, t.dims, what);
  t.bytes = volume.grid.voxelCount() * (t.integer ? 2 : 4);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  std::vector<std::int16_t> converted;
  forEachSlab(volume, [&](std::int64_t k0, std::int64_t slices, const float* values) {
    const std::size_t n = static_cast<std::size_t>(t.dims[0]) * t.dims[1] * slices;
    if (!t.integer) {
      glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, int(k0), t.dims[0], t.dims[1], int(slices), GL_RED,
                      GL_FLOAT, values);
      return;
    }
    converted.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      converted[i] = static_cast<std::int16_t>(values[i] - t.offset);
    glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, int(k0), t.dims[0], t.dims[1], int(slices),
                    GL_RED_INTEGER, GL_SHORT, converted.data());
  });
  checkGlError(what);
  return t;
}

void uploadFloatVolume(const Volume& volume, VolumeTexture& into, const char* what) {
  const std::array<int, 3> dims = textureDims(volume.grid.dims, what);
  if (!into.texture || into.dims != dims || into.integer) {
    into.texture = allocate3D(GL_R32F, dims, what);
    into.dims = dims;
    into.integer = false;
    into.bytes = volume.grid.voxelCount() * 4;
  }
  glBindTexture(GL_TEXTURE_3D, into.texture.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  forEachSlab(volume, [&](std::int64_t k0, std::int64_t slices, const float* values) {
    glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, int(k0), dims[0], dims[1], int(slices), GL_RED,
                    GL_FLOAT, values);
  });
  checkGlError(what);
}

VolumeTexture uploadCells(const MacrocellGrid& cells, const char* what) {
  VolumeTexture t;
  t.dims = textureDims(cells.cells, what);
  std::vector<float> ranges(static_cast<std::size_t>(cells.cellCount()) * 2);
  for (std::size_t c = 0; c < ranges.size() / 2; ++c) {
    ranges[2 * c] = cells.low(c);
    ranges[2 * c + 1] = cells.high(c);
  }
  t.texture = allocate3D(GL_RG32F, t.dims, what);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, t.dims[0], t.dims[1], t.dims[2], GL_RG, GL_FLOAT,
                  ranges.data());
  t.bytes = static_cast<std::int64_t>(ranges.size() * sizeof(float));
  checkGlError(what);
  return t;
}

VolumeTexture uploadColour(const std::array<const Volume*, 3>& channels, const char* what) {
  VolumeTexture t;
  const Grid& grid = channels[0]->grid;
  t.dims = textureDims(grid.dims, what);
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(grid.voxelCount()) * 4, 255);
  for (int c = 0; c < 3; ++c) {
    std::size_t i = 0;
    forEachVoxelValue(*channels[c], [&](float v) {
      rgba[4 * i++ + c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    });
  }
  t.texture = allocate3D(GL_RGBA8, t.dims, what);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, t.dims[0], t.dims[1], t.dims[2], GL_RGBA,
                  GL_UNSIGNED_BYTE, rgba.data());
  t.bytes = static_cast<std::int64_t>(rgba.size());
  checkGlError(what);
  return t;
}

Texture uploadOpacityTable(const OpacityTable& table) {
  Texture t = allocate2D(GL_R32F, OpacityTable::kEntries, 1);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, OpacityTable::kEntries, 1, GL_RED, GL_FLOAT,
                  table.table().data());
  checkGlError("the opacity table");
  return t;
}

Texture uploadColormaps(const std::array<const Colormap*, 3>& maps) {
  std::vector<float> rows(static_cast<std::size_t>(Colormap::kEntries) * 4 * maps.size(), 1.0f);
  for (std::size_t m = 0; m < maps.size(); ++m) {
    if (!maps[m]) continue;
    for (int i = 0; i < Colormap::kEntries; ++i) {
      const Rgb& c = maps[m]->table()[static_cast<std::size_t>(i)];
      float* out = rows.data() + (m * Colormap::kEntries + static_cast<std::size_t>(i)) * 4;
      out[0] = c.r;
      out[1] = c.g;
      out[2] = c.b;
    }
  }
  Texture t = allocate2D(GL_RGBA32F, Colormap::kEntries, static_cast<int>(maps.size()));
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, Colormap::kEntries, static_cast<int>(maps.size()),
                  GL_RGBA, GL_FLOAT, rows.data());
  checkGlError("the colour maps");
  return t;
}

VolumeTexture uploadStacked(const std::vector<const Volume*>& volumes,
                            std::vector<int>& firstSlices, const char* what) {
  std::array<std::int64_t, 3> size{1, 1, 0};
  firstSlices.clear();
  for (const Volume* v : volumes) {
    firstSlices.push_back(static_cast<int>(size[2]));
    size[0] = std::max(size[0], v->grid.dims[0]);
    size[1] = std::max(size[1], v->grid.dims[1]);
    size[2] += v->grid.dims[2];
  }
  VolumeTexture t;
  t.dims = textureDims(size, what);
  t.texture = allocate3D(GL_R32F, t.dims, what);
  t.bytes = size[0] * size[1] * size[2] * 4;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (std::size_t i = 0; i < volumes.size(); ++i) {
    const auto& d = volumes[i]->grid.dims;
    forEachSlab(*volumes[i], [&](std::int64_t k0, std::int64_t slices, const float* values) {
      glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, firstSlices[i] + int(k0), int(d[0]), int(d[1]),
                      int(slices), GL_RED, GL_FLOAT, values);
    });
  }
  checkGlError(what);
  return t;
}

Texture uploadColourRows(const std::vector<std::vector<Rgb>>& rows, const char* what) {
  std::size_t width = 1;
  for (const auto& row : rows) width = std::max(width, row.size());
  GLint limit = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &limit);
  if (width > static_cast<std::size_t>(limit))
    throw Error(std::string("--renderer gpu: ") + what + " has " + std::to_string(width) +
                " entries; this GPU's textures hold at most " + std::to_string(limit) +
                " (use --renderer fast)");
  std::vector<float> texels(width * 4 * std::max<std::size_t>(rows.size(), 1), 0.0f);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t i = 0; i < rows[r].size(); ++i) {
      float* out = texels.data() + (r * width + i) * 4;
      out[0] = rows[r][i].r, out[1] = rows[r][i].g, out[2] = rows[r][i].b, out[3] = 1;
    }
  const int height = static_cast<int>(std::max<std::size_t>(rows.size(), 1));
  Texture t = allocate2D(GL_RGBA32F, static_cast<int>(width), height);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, static_cast<int>(width), height, GL_RGBA, GL_FLOAT,
                  texels.data());
  checkGlError(what);
  return t;
}

}  // namespace boldray::gl
