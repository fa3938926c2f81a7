#pragma once
// The parts every synthetic dataset is made of (engine/synth.cpp, engine/synth_realistic.cpp):
// the random stream, the grids' placement, the anatomy, int16 storage. Not installed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "boldray/engine/synth.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/util/progress.h"
#include "boldray/volume/volume.h"

namespace boldray::engine {

/// splitmix64 + Box–Muller: the same numbers from the same seed on every platform
/// (std::normal_distribution is not specified bit for bit).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  double normal() {
    if (hasSpare_) {
      hasSpare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform())), phi = 2 * std::numbers::pi * uniform();
    spare_ = r * std::sin(phi);
    hasSpare_ = true;
    return r * std::cos(phi);
  }

 private:
  std::uint64_t state_;
  double spare_ = 0;
  bool hasSpare_ = false;
};

/// Where every synthetic grid is centred: the templates' boxes are centred here.
inline const Vec3 kBrainCentreWorld{0, -18, 18};

/// LAS storage (as scanners and FSL write) or RAS, voxel box centred on `centreWorld`.
inline Mat4 storageWorldFromVoxel(const std::int64_t dims[3], const double spacing[3],
                                  Vec3 centreWorld, bool ras = false) {
  Mat4 m = Mat4::identity();
  m.m[0][0] = ras ? spacing[0] : -spacing[0];
  m.m[1][1] = spacing[1];
  m.m[2][2] = spacing[2];
  const Vec3 centreVoxel{(dims[0] - 1) / 2.0, (dims[1] - 1) / 2.0, (dims[2] - 1) / 2.0};
  const Vec3 offset = centreWorld - m.transformVector(centreVoxel);
  for (int a = 0; a < 3; ++a) m.m[a][3] = offset[a];
  return m;
}

inline std::vector<std::uint8_t> int16Bytes(const std::vector<std::int16_t>& v) {
  std::vector<std::uint8_t> bytes(v.size() * 2);
  std::memcpy(bytes.data(), v.data(), bytes.size());
  return bytes;
}

inline std::int16_t toInt16(double v) {
  return static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
}

/// A subject's T1: `shape`'s anatomy grid resampled from `source` (or the phantom), with noise
/// from `random`.
struct SyntheticAnatomy {
  Volume volume;  ///< the voxels as float, for making the run
  std::vector<std::int16_t> voxels;
  io::NiftiWriteSpec spec;
};

/// `shape`'s anatomy resampled from `source` (or the phantom), with noise from `random`.
SyntheticAnatomy makeAnatomy(const DatasetShape& shape, const std::optional<Volume>& source,
                             Random& random, Progress& progress);

/// The real anatomy to resample, when `anatomySource` names an existing file.
std::optional<Volume> anatomySourceVolume(const std::string& anatomySource, Warnings& warnings);

}  // namespace boldray::engine
