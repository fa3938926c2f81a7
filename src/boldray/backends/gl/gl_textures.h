#pragma once
// The scene's data as GPU textures: volumes in their own type (R16I or R32F), macrocell ranges
// (RG32F), RGB anatomy (RGBA8) and the small tables. Every upload checks the driver's limits
// first and names what did not fit.

#include <array>
#include <cstdint>
#include <vector>

#include "boldray/appearance/colormap.h"
#include "boldray/appearance/transfer_function.h"
#include "boldray/backends/gl/gl_program.h"
#include "boldray/volume/macrocell_grid.h"
#include "boldray/volume/volume.h"

namespace boldray::gl {

/// A 3D texture of one volume.
struct VolumeTexture {
  Texture texture;
  std::array<int, 3> dims{0, 0, 0};
  bool integer = false;  ///< R16I holding value − offset; else R32F
  float offset = 0;
  std::int64_t bytes = 0;
};

/// The anatomy in the type it came in: R16I (value − offset) when every voxel is an integer and
/// their range fits 16 bits (MRI stored as int16 or uint8), else R32F. Uploaded a slab of
/// slices at a time, so a bricked anatomy is never held linear in full.
VolumeTexture uploadAnatomy(const Volume& volume, const char* what);
/// A float volume (a time point, the baseline, an activity volume) as R32F; reuses `into`'s
/// storage when its size matches (a time point streamed on demand).
void uploadFloatVolume(const Volume& volume, VolumeTexture& into, const char* what);
/// Per-cell value ranges as RG32F (low, high; ±infinity kept).
VolumeTexture uploadCells(const MacrocellGrid& cells, const char* what);
/// The red, green and blue channels (0–255) as one RGBA8 texture.
VolumeTexture uploadColour(const std::array<const Volume*, 3>& channels, const char* what);
/// The opacity table as one R32F row.
Texture uploadOpacityTable(const OpacityTable& table);
/// Colour maps as RGBA32F rows of Colormap::kEntries: anatomy, activity, negative activity.
Texture uploadColormaps(const std::array<const Colormap*, 3>& maps);
/// Several float volumes in one R32F texture, stacked along z (a texture unit for all the
/// overlay layers); `firstSlices` receives where each begins.
VolumeTexture uploadStacked(const std::vector<const Volume*>& volumes,
                            std::vector<int>& firstSlices, const char* what);
/// Rows of colours as one RGBA32F texture, each row as wide as the longest.
Texture uploadColourRows(const std::vector<std::vector<Rgb>>& rows, const char* what);

}  // namespace boldray::gl
