#pragma once
// Colour maps are data (NiiVue's cmaps/*.json): control points in data/colormaps/NAME.json,
// expanded into a 256-entry table when loaded. Adding a map is adding a file
// (scripts/make-colormaps.py writes the ones taken from matplotlib and other tools).

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace boldray {

/// Linear RGB colour, channels in [0, 1].
struct Rgb {
  float r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// What a map is for (the file's "kind"): a magnitude, a signed value about a centre, an angle.
enum class ColormapKind { Unspecified, Sequential, Diverging, Cyclic, Rainbow };
/// How CIELAB L* runs along a map, where its file claims it (the "lightness" key): a claim the
/// unit tests hold every shipped map to.
enum class Lightness { Unclaimed, Increasing, Decreasing };

/// What a colour map file says about its map besides the colours.
struct ColormapInfo {
  ColormapKind kind = ColormapKind::Unspecified;
  Lightness lightness = Lightness::Unclaimed;
  std::string source;  ///< where the numbers come from
};

std::string_view colormapKindName(ColormapKind kind);

/// A colour lookup table over normalized intensity [0, 1].
class Colormap {
 public:
  static constexpr int kEntries = 256;

  Colormap() = default;
  Colormap(std::string name, std::array<Rgb, kEntries> table);

  /// Builds a table from control points: `positions` ascending in [0, 255], one colour each
  /// (0–255 per channel), linearly interpolated in between (the NiiVue JSON layout).
  static Colormap fromControlPoints(std::string name, const std::vector<double>& positions,
                                    const std::vector<std::array<double, 3>>& colours);

  const std::string& name() const { return name_; }
  /// Colour at normalized intensity `t` (clamped to [0, 1]), linear between entries.
  Rgb lookup(double t) const;
  const std::array<Rgb, kEntries>& table() const { return table_; }
  const ColormapInfo& info() const { return info_; }
  void setInfo(ColormapInfo info) { info_ = std::move(info); }

 private:
  std::string name_;
  ColormapInfo info_;
  std::array<Rgb, kEntries> table_{};
};

/// Folders searched for `colormaps/NAME.json`, in order: $BOLDRAY_DATA_DIR, `../share/boldray`
/// beside the binary holding the library (libboldray.so or the executable), beside the
/// executable, the source tree's `data/` (builds run in place), the configured install prefix.
std::vector<std::string> dataDirectories();

/// Loads `NAME` from the first data folder that has it, or a file when `NAME` ends in `.json`
/// (the map is then named by its path); throws an Error listing the maps there when none does,
/// or naming the file and field when the JSON is malformed.
Colormap loadColormap(const std::string& name);

/// Parses one colour map file.
Colormap loadColormapFile(const std::string& path, const std::string& name);

/// Names of the colour maps found in the data folders, sorted.
std::vector<std::string> availableColormaps();

}  // namespace boldray
