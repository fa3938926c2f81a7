#pragma once
// Overlay layers: 3D maps and label images over the anatomy and the run, each placed by its own
// header (`--overlay FILE[:key=value,…]`). The options as a user writes them, the files as a
// study loads them once, and the layers as a scene draws them (render/scene.h's OverlayLayer).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boldray/appearance/auto_defaults.h"
#include "boldray/appearance/colormap.h"
#include "boldray/engine/options.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/render/scene.h"
#include "boldray/volume/macrocell_grid.h"

namespace boldray::engine {

/// The keys `--overlay` takes, in the order its text writes them.
const std::vector<std::string>& overlayKeys();

/// Parses `FILE[:key=value,…]`: the keys follow the last ':' whose first item holds '=' or is a
/// bare key (`labels`, `outline`), so a path may hold ':' elsewhere. `labels=A,B` takes the names
/// after it up to the next key. Throws Error naming the option, the key and the keys it knows.
OverlayOptions parseOverlay(const std::string& text);
/// The text that parses back into `overlay` (its keys that differ from the defaults).
std::string overlayText(const OverlayOptions& overlay);

/// The tables beside a label image that give its colours and names, those that exist:
/// X.nii.lut, X.lut, X.nii.txt, X.txt, X.tsv for X.nii[.gz] (what loadOverlay reads, and what
/// an exported page carries with it).
std::vector<std::string> labelTablesBeside(const std::string& imagePath);

/// An overlay's file as a study holds it, loaded once per path (and kind).
struct OverlayData {
  Volume volume;        ///< a map's values, or a label image's integer labels
  ActivityScale scale;  ///< a map's default threshold and full-colour magnitude
  MacrocellGrid cells;  ///< a map's value ranges
  /// Labels: each label's name (the list beside the file, a BIDS dseg.tsv, else "label N") and
  /// colour (a mricron .lut or the dseg.tsv's colour beside the file, else a palette).
  std::map<std::int64_t, std::string> names;
  std::map<std::int64_t, Rgb> colours;
};

/// Loads an overlay's file: a 3D map, or with `labels` an image of integer labels with its
/// names and colours. Throws Error naming the file for a 4D file, a non-integer label, a bad
/// list or colour table.
std::shared_ptr<const OverlayData> loadOverlay(const OverlayOptions& overlay, Warnings& warnings);

/// What a scene's overlay layer points to, owned per scene.
struct OverlayResources {
  std::shared_ptr<const OverlayData> data;
  Colormap colormap, negativeColormap;
  Volume labelIndices;  ///< labels: the shown labels' colour indices (OverlayLayer::labels)
  std::vector<Rgb> labelColours;
  MacrocellGrid labelCells;
};

/// Makes the scene layer of `overlay` from its loaded `data` into `resources` (which the layer
/// points into). Throws Error for an unknown colour map or label name, a bad threshold.
OverlayLayer makeOverlayLayer(const OverlayOptions& overlay,
                              std::shared_ptr<const OverlayData> data, OverlayResources& resources);

/// The outline of labels: each voxel of `labels` (non-zero) that has a face neighbour with
/// another value or lies on the lattice's edge keeps its value, the others become 0 — a label
/// minus its binary erosion (6-connected, outside counted as another label).
Volume labelOutline(const Volume& labels);

}  // namespace boldray::engine
