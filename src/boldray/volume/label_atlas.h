#pragma once
// A label atlas: an integer image whose voxels name regions (AAL, AICHA, JHU, …), placed in
// world space by its own header like any volume, and the list of its labels' names.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "boldray/util/error.h"
#include "boldray/volume/volume.h"

namespace boldray {

struct LabelAtlas {
  std::string name;  ///< what the user called it (`aal`, or the file's path)
  Volume labels;     ///< float voxels holding integer labels; 0 = no region
  std::map<std::int64_t, std::string> names;

  /// The label of the atlas voxel nearest to `posWorld` (the voxel whose centre is closest in
  /// voxel space, as nibabel's `round(inv(affine) @ p)`); 0 outside the atlas or on NaN.
  std::int64_t labelAt(Vec3 posWorld) const;
  /// The name of `label`: its listed name, "" for 0, else "label N".
  std::string nameOf(std::int64_t label) const;
};

/// Parses a label list in the layouts Debian's mricron-data ships: `index name [extra…]`
/// (space-separated: aal.nii.txt, AICHAmc.nii.txt) and `index<TAB>name` (JHU); CR LF or LF,
/// blank lines and `#` comments skipped. Throws Error naming `fileName` and the line for a line
/// that does not start with an integer index followed by a name.
std::map<std::int64_t, std::string> parseLabelList(std::string_view text,
                                                   std::string_view fileName);

/// Loads the label image `imagePath` and its names from `labelsPath`, or, when that is empty,
/// from the list beside the image if there is one (`X.nii.txt` for `X.nii[.gz]`, or `X.txt`);
/// without a list, labels are named by number, with a warning. Throws Error for a 4D image, a
/// non-integer label, or a bad list, naming the file.
LabelAtlas loadLabelAtlas(const std::string& name, const std::string& imagePath,
                          const std::string& labelsPath, Warnings& warnings);

}  // namespace boldray
