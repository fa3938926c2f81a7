#include "boldray/volume/label_atlas.h"

#include <cmath>
#include <filesystem>

#include "boldray/io/file_bytes.h"

namespace boldray {

std::int64_t LabelAtlas::labelAt(Vec3 posWorld) const {
  const Vec3 v = labels.grid.voxelFromWorld.transformPoint(posWorld);
  std::array<std::int64_t, 3> i{};
  for (int a = 0; a < 3; ++a) {
    const double r = std::floor(v[a] + 0.5);
    if (!(r >= 0 && r < double(labels.grid.dims[a]))) return 0;
    i[a] = static_cast<std::int64_t>(r);
  }
  const float label = labels.voxels[static_cast<std::size_t>(
      i[0] + labels.grid.dims[0] * (i[1] + labels.grid.dims[1] * i[2]))];
  return std::isnan(label) ? 0 : static_cast<std::int64_t>(label);
}

std::string LabelAtlas::nameOf(std::int64_t label) const {
  if (label == 0) return "";
  const auto it = names.find(label);
  return it != names.end() ? it->second : "label " + std::to_string(label);
}

namespace {

std::string_view trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

}  // namespace

std::map<std::int64_t, std::string> parseLabelList(std::string_view text,
                                                   std::string_view fileName) {
  std::map<std::int64_t, std::string> names;
  int lineNumber = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    const std::string_view line = trimmed(text.substr(0, end));
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++lineNumber;
    if (line.empty() || line.front() == '#') continue;
    // JHU's layout separates index and name by a tab (a name may then hold spaces); mricron's
    // own by spaces, with a third column (a colour or an atlas code) that is not the name.
    const bool tabbed = line.find('\t') != std::string_view::npos;
    const auto gap = line.find_first_of(tabbed ? "\t" : " ");
    const std::string_view index = line.substr(0, gap);
    std::string_view name =
        gap == std::string_view::npos ? std::string_view{} : trimmed(line.substr(gap + 1));
    if (!tabbed)
      name = name.substr(0, name.find(' '));
    else
      name = trimmed(name.substr(0, name.find('\t')));
    std::size_t used = 0;
    std::int64_t label = 0;
    try {
      label = std::stoll(std::string(index), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != index.size() || index.empty() || name.empty())
      throw Error(std::string(fileName) + ": line " + std::to_string(lineNumber) +
                  ": expected 'INDEX NAME' or 'INDEX<TAB>NAME', got '" + std::string(line) + "'");
    names[label] = std::string(name);
  }
  return names;
}

namespace {

/// The label list beside `imagePath`, or "" when there is none.
std::string labelListBeside(const std::string& imagePath) {
  namespace fs = std::filesystem;
  std::string stem = imagePath;
  if (stem.ends_with(".gz")) stem.resize(stem.size() - 3);
  std::string bare = stem;
  if (bare.ends_with(".nii")) bare.resize(bare.size() - 4);
  for (const std::string& candidate : {stem + ".txt", bare + ".txt"})
    if (fs::is_regular_file(candidate)) return candidate;
  return "";
}

}  // namespace

LabelAtlas loadLabelAtlas(const std::string& name, const std::string& imagePath,
                          const std::string& labelsPath, Warnings& warnings) {
  LabelAtlas atlas;
  atlas.name = name;
  io::NiftiHeader header;
  Warnings imageWarnings;
  atlas.labels = loadStructuralVolume(imagePath, imageWarnings, {}, &header);
  if (header.dim[0] > 3 && header.dim[4] > 1)
    throw Error(imagePath + ": dim[4]: an atlas is one 3D label image, this has " +
                std::to_string(header.dim[4]) + " volumes");
  for (const std::string& w : imageWarnings) warnings.push_back("atlas: " + w);
  for (const float v : atlas.labels.voxels)
    if (!std::isnan(v) && (v != std::floor(v) || v < 0))
      throw Error(imagePath + ": voxel value " + std::to_string(v) +
                  " is not a label (atlases hold whole numbers ≥ 0)");
  const std::string list = labelsPath.empty() ? labelListBeside(imagePath) : labelsPath;
  if (list.empty()) {
    warnings.push_back("atlas " + imagePath +
                       ": no label list beside it; regions are named by number (give "
                       "--atlas-labels FILE)");
    return atlas;
  }
  atlas.names = parseLabelList(io::readTextFile(list, "a label list"), list);
  return atlas;
}

}  // namespace boldray
