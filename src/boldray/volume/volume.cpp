#include "boldray/volume/volume.h"

#include "boldray/volume/bricked_volume.h"

#include <algorithm>

namespace boldray {

Grid Grid::make(std::array<std::int64_t, 3> dims, const Mat4& worldFromVoxel,
                TransformSource source, int code) {
  Grid g;
  g.dims = dims;
  g.worldFromVoxel = worldFromVoxel;
  const auto inverse = inverseAffine(worldFromVoxel);
  if (!inverse) throw Error("voxel-to-world transform is not invertible");
  g.voxelFromWorld = *inverse;
  g.source = source;
  g.transformCode = code;
  return g;
}

Vec3 Grid::spacingMm() const {
  return {length(worldFromVoxel.column(0)), length(worldFromVoxel.column(1)),
          length(worldFromVoxel.column(2))};
}

double Grid::minSpacingMm() const {
  const Vec3 s = spacingMm();
  return std::min({s.x, s.y, s.z});
}

std::array<Vec3, 8> Grid::cornersWorld() const {
  std::array<Vec3, 8> corners;
  for (int c = 0; c < 8; ++c) {
    const Vec3 posVoxel{(c & 1) ? static_cast<double>(dims[0]) - 0.5 : -0.5,
                        (c & 2) ? static_cast<double>(dims[1]) - 0.5 : -0.5,
                        (c & 4) ? static_cast<double>(dims[2]) - 0.5 : -0.5};
    corners[c] = worldFromVoxel.transformPoint(posVoxel);
  }
  return corners;
}

Vec3 Grid::centreWorld() const {
  return worldFromVoxel.transformPoint({(static_cast<double>(dims[0]) - 1) / 2,
                                        (static_cast<double>(dims[1]) - 1) / 2,
                                        (static_cast<double>(dims[2]) - 1) / 2});
}

bool sampleTrilinear(const Volume& volume, Vec3 posVoxel, double& value) {
  const auto& d = volume.grid.dims;
  double f[3];
  std::int64_t i0[3], i1[3];
  for (int a = 0; a < 3; ++a) {
    const double n = static_cast<double>(d[a]);
    const double p = posVoxel[a];
    if (!(p >= -0.5 && p <= n - 0.5)) return false;
    const double clamped = std::clamp(p, 0.0, n - 1.0);
    const double fl = std::floor(clamped);
    i0[a] = static_cast<std::int64_t>(fl);
    i1[a] = std::min(i0[a] + 1, d[a] - 1);
    f[a] = clamped - fl;
  }
  auto v = [&](int dx, int dy, int dz) {
    return static_cast<double>(
        volume.at(dx ? i1[0] : i0[0], dy ? i1[1] : i0[1], dz ? i1[2] : i0[2]));
  };
  const double c00 = v(0, 0, 0) * (1 - f[0]) + v(1, 0, 0) * f[0];
  const double c10 = v(0, 1, 0) * (1 - f[0]) + v(1, 1, 0) * f[0];
  const double c01 = v(0, 0, 1) * (1 - f[0]) + v(1, 0, 1) * f[0];
  const double c11 = v(0, 1, 1) * (1 - f[0]) + v(1, 1, 1) * f[0];
  const double c0 = c00 * (1 - f[1]) + c10 * f[1];
  const double c1 = c01 * (1 - f[1]) + c11 * f[1];
  value = c0 * (1 - f[2]) + c1 * f[2];
  return true;
}

Grid gridFromHeader(const io::NiftiHeader& header, std::string_view fileName, Warnings& warnings) {
  const WorldTransform t = chooseWorldFromVoxel(header, fileName, warnings);
  return Grid::make({header.dim[1], header.dim[2], header.dim[3]}, t.worldFromVoxel, t.source,
                    t.code);
}

Volume volumeFromImage(const io::NiftiImage& image, std::int64_t t, const Grid& grid) {
  Volume v;
  v.grid = grid;
  v.voxels.resize(static_cast<std::size_t>(grid.voxelCount()));
  io::convertToFloat(image.header(), image.volumeBytes(t), v.voxels.data());
  return v;
}

bool isColourImage(const io::NiftiHeader& h) {
  return io::dataTypeInfo(h.datatype).kind == io::DataKind::Colour;
}

std::array<Volume, 3> loadColourChannels(const io::NiftiSource& source, const Grid& grid,
                                         const io::ReadOptions& options) {
  const io::NiftiImage image = io::readNifti(source, options);
  if (!isColourImage(image.header()))
    throwFileError(source.path, "datatype", "is not an RGB image");
  std::array<Volume, 3> channels;
  for (int c = 0; c < 3; ++c) {
    channels[c].grid = grid;
    channels[c].voxels.resize(static_cast<std::size_t>(grid.voxelCount()));
    io::convertChannelToFloat(image.header(), image.volumeBytes(0), c, channels[c].voxels.data());
  }
  return channels;
}

Volume loadStructuralVolume(const io::NiftiSource& source, Warnings& warnings,
                            const io::ReadOptions& options, io::NiftiHeader* header,
                            VolumeStorage storage) {
  const std::string& path = source.path;
  io::NiftiImage image = io::readNifti(source, options);
  if (header) *header = image.header();
  warnings.insert(warnings.end(), image.info.warnings.begin(), image.info.warnings.end());
  if (image.header().volumes > 1)
    warnings.push_back(path + ": has " + std::to_string(image.header().volumes) +
                       " volumes; using the first as the structural volume");
  const Grid grid = gridFromHeader(image.header(), path, warnings);
  if (storage == VolumeStorage::Float) return volumeFromImage(image, 0, grid);
  Volume v;
  v.grid = grid;
  v.bricked = std::make_shared<const BrickedVolume>(makeBricked(image, 0));
  return v;
}

float Volume::brickedAt(std::int64_t i, std::int64_t j, std::int64_t k) const {
  return bricked->value(i, j, k);
}

void Volume::brickedRow(std::int64_t j, std::int64_t k, float* out) const {
  bricked->row(j, k, out);
}

}  // namespace boldray
