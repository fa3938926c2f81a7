#include "boldray/volume/bricked_volume.h"

#include <algorithm>

namespace boldray {

BrickedVolume makeBricked(const Volume& volume) {
  constexpr int B = BrickedVolume::kBrick, S = BrickedVolume::kStored;
  BrickedVolume b;
  b.dims = volume.grid.dims;
  for (int a = 0; a < 3; ++a) b.bricks[a] = (b.dims[a] + B - 1) / B;
  b.values.resize(static_cast<std::size_t>(b.bricks[0] * b.bricks[1] * b.bricks[2] *
                                           BrickedVolume::kBrickValues));
  std::size_t out = 0;
  for (std::int64_t bz = 0; bz < b.bricks[2]; ++bz)
    for (std::int64_t by = 0; by < b.bricks[1]; ++by)
      for (std::int64_t bx = 0; bx < b.bricks[0]; ++bx)
        for (int z = 0; z < S; ++z)
          for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x)
              b.values[out++] = volume.at(std::min(bx * B + x, b.dims[0] - 1),
                                          std::min(by * B + y, b.dims[1] - 1),
                                          std::min(bz * B + z, b.dims[2] - 1));
  return b;
}

}  // namespace boldray
