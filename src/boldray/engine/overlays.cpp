#include "boldray/engine/overlays.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "boldray/io/file_bytes.h"
#include "boldray/util/parse.h"
#include "boldray/volume/label_atlas.h"

namespace boldray::engine {
namespace {

constexpr const char* kOption = "--overlay";
constexpr double kTransparentFloor = 0.5;

bool isKey(const std::string& key) {
  const auto& keys = overlayKeys();
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

std::string keyList() {
  std::string text;
  for (const std::string& k : overlayKeys()) text += (text.empty() ? "" : ", ") + k;
  return text;
}

/// The items of a key list split at commas.
std::vector<std::string> items(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    out.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

/// Whether `text` (after a ':') starts a key list: its first item is key=value (a key unknown
/// then named in the error, not taken for part of the path) or a bare key.
bool startsKeys(const std::string& text) {
  const std::string first = items(text).front();
  return first.find('=') != std::string::npos || isKey(first);
}

double numberOf(const std::string& spec, const std::string& key, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v))
    throw Error(std::string(kOption) + " " + spec + ": " + key + "=" + value + " is not a number");
  return v;
}

template <typename Enum>
Enum choiceOf(const std::string& spec, const std::string& key, const std::string& value,
              const NamedValues<Enum>& names) {
  std::string known;
  for (const auto& [name, v] : names) {
    if (name == value) return v;
    known += (known.empty() ? "" : ", ") + name;
  }
  throw Error(std::string(kOption) + " " + spec + ": " + key + "=" + value + " is not one of " +
              known);
}

/// A label's colour from a palette of well-separated hues (golden-angle steps), for a label
/// image without a colour table.
Rgb paletteColour(std::int64_t label) {
  const double hue = std::fmod(static_cast<double>(label) * 0.618033988749895, 1.0) * 6;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector, v = 0.95, s = 0.75;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  const double rgb[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  const double* c = rgb[sector % 6];
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

/// The file's name without .nii.gz / .nii.
std::string bareName(const std::string& path) {
  std::string bare = path;
  if (bare.ends_with(".gz")) bare.resize(bare.size() - 3);
  if (bare.ends_with(".nii")) bare.resize(bare.size() - 4);
  return bare;
}

/// A mricron / ImageJ colour table: 768 bytes, 256 reds then 256 greens then 256 blues (an
/// ImageJ table may carry a 32-byte header first). Label L takes entry L; labels past 255 have
/// no entry (mricron wraps them, so two regions would share a colour) and are left out.
std::map<std::int64_t, Rgb> readLut(const std::string& path, const std::set<std::int64_t>& labels) {
  const std::string bytes = io::readTextFile(path, "a colour table (.lut)", 1 << 20);
  if (bytes.size() != 768 && bytes.size() != 800)
    throw Error(path +
                ": a .lut colour table holds 768 bytes (256 reds, greens, blues), this "
                "holds " +
                std::to_string(bytes.size()));
  const std::size_t skip = bytes.size() - 768;
  std::map<std::int64_t, Rgb> colours;
  for (const std::int64_t label : labels) {
    if (label > 255) break;  // the set is ordered
    const auto i = static_cast<std::size_t>(label);
    const auto byte = [&](std::size_t at) {
      return static_cast<float>(static_cast<unsigned char>(bytes[skip + at])) / 255.0f;
    };
    colours[label] = {byte(i), byte(256 + i), byte(512 + i)};
  }
  return colours;
}

/// A BIDS segmentation table (dseg.tsv): columns index and name, optionally color (#RRGGBB).
void readDsegTsv(const std::string& path, OverlayData& data) {
  const std::string text = io::readTextFile(path, "a BIDS segmentation table (dseg.tsv)");
  std::vector<std::vector<std::string>> rows;
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    rows.push_back(tsvCells(line));
  }
  if (rows.empty()) throw Error(path + ": no header row (index, name)");
  const auto column = [&](const std::string& name) {
    const auto& header = rows.front();
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int index = column("index"), name = column("name"), color = column("color");
  if (index < 0 || name < 0)
    throw Error(path + ": the header row needs the columns index and name");
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::string where = path + ": row " + std::to_string(r + 1);
    if (static_cast<int>(row.size()) <= std::max({index, name, color}))
      throw Error(where + ": fewer cells than the header");
    char* end = nullptr;
    const long long label = std::strtoll(row[index].c_str(), &end, 10);
    if (row[index].empty() || *end != '\0') throw Error(where + ": index '" + row[index] + "'");
    data.names[label] = row[name];
    if (color >= 0 && row[color] != "n/a") {
      const std::string& c = row[color];
      unsigned value = 0;
      if (c.size() != 7 || c[0] != '#' || std::sscanf(c.c_str() + 1, "%6x", &value) != 1)
        throw Error(where + ": color '" + c + "' is not #RRGGBB");
      data.colours[label] = {((value >> 16) & 255) / 255.0f, ((value >> 8) & 255) / 255.0f,
                             (value & 255) / 255.0f};
    }
  }
}

/// Names and colours of a label image's labels, from the files beside it.
void labelTablesOf(const std::string& path, OverlayData& data, Warnings& warnings) {
  namespace fs = std::filesystem;
  std::set<std::int64_t> present;
  for (const float v : data.volume.voxels)
    if (v > 0) present.insert(static_cast<std::int64_t>(v));
  const std::string bare = bareName(path);
  if (fs::is_regular_file(bare + ".tsv")) readDsegTsv(bare + ".tsv", data);
  for (const std::string& lut : {bare + ".nii.lut", bare + ".lut"})
    if (data.colours.empty() && fs::is_regular_file(lut)) {
      data.colours = readLut(lut, present);
      const auto past =
          static_cast<std::size_t>(std::distance(present.upper_bound(255), present.end()));
      if (past > 0)
        warnings.push_back("overlay " + path + ": " + std::to_string(past) +
                           " labels above 255, past the 256 entries of " + lut +
                           ", take a palette");
    }
  if (data.colours.empty())
    warnings.push_back("overlay " + path +
                       ": no colour table beside it (.lut or dseg.tsv); labels take a palette");
  for (const std::int64_t label : present)
    if (!data.colours.count(label)) data.colours[label] = paletteColour(label);
}

}  // namespace

std::vector<std::string> labelTablesBeside(const std::string& imagePath) {
  const std::string bare = bareName(imagePath);
  std::vector<std::string> found;
  for (const char* table : {".nii.lut", ".lut", ".nii.txt", ".txt", ".tsv"})
    if (std::filesystem::is_regular_file(bare + table)) found.push_back(bare + table);
  return found;
}

const std::vector<std::string>& overlayKeys() {
  static const std::vector<std::string> keys = {
      "cmap", "neg-cmap",       "threshold", "neg-threshold", "opacity",
      "sign", "threshold-mode", "blend",     "labels",        "outline"};
  return keys;
}

OverlayOptions parseOverlay(const std::string& spec) {
  OverlayOptions o;
  // The keys follow the last ':' that starts a key list.
  std::size_t colon = spec.rfind(':');
  while (colon != std::string::npos && !startsKeys(spec.substr(colon + 1)))
    colon = colon == 0 ? std::string::npos : spec.rfind(':', colon - 1);
  o.path = spec.substr(0, colon);
  if (o.path.empty()) throw Error(std::string(kOption) + " '" + spec + "': no file");
  if (colon == std::string::npos) return o;
  std::string lastKey;
  for (const std::string& item : items(spec.substr(colon + 1))) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (!isKey(key)) {
      if (lastKey == "labels" && eq == std::string::npos && !item.empty()) {
        o.labelNames.push_back(item);  // labels=A,B,C
        continue;
      }
      throw Error(std::string(kOption) + " " + spec + ": unknown key '" + key +
                  "' (keys: " + keyList() + ")");
    }
    lastKey = key;
    const bool bare = key == "labels" || key == "outline";
    if (eq == std::string::npos && !bare)
      throw Error(std::string(kOption) + " " + spec + ": " + key + " needs a value (" + key +
                  "=...)");
    if (key == "cmap") o.colormap = value;
    if (key == "neg-cmap") o.negativeColormap = value;
    if (key == "threshold") o.threshold = numberOf(spec, key, value);
    if (key == "neg-threshold") o.negativeThreshold = numberOf(spec, key, value);
    if (key == "opacity") o.opacity = numberOf(spec, key, value);
    if (key == "sign") o.sign = choiceOf(spec, key, value, activitySignNames());
    if (key == "threshold-mode") o.thresholdMode = choiceOf(spec, key, value, thresholdModeNames());
    if (key == "blend") o.blend = choiceOf(spec, key, value, layerBlendNames());
    if (key == "labels") {
      o.labels = true;
      if (!value.empty()) o.labelNames.push_back(value);
    }
    if (key == "outline") {
      if (!value.empty())
        throw Error(std::string(kOption) + " " + spec + ": outline takes no value");
      o.outline = true;
    }
  }
  if (!(o.opacity >= 0 && o.opacity <= 1))
    throw Error(std::string(kOption) + " " + spec + ": opacity must be in 0..1");
  if ((o.threshold && *o.threshold < 0) || (o.negativeThreshold && *o.negativeThreshold < 0))
    throw Error(std::string(kOption) + " " + spec + ": a threshold must be 0 or more");
  if (o.outline && !o.labels)
    throw Error(std::string(kOption) + " " + spec +
                ": outline draws a label image's boundary; "
                "add the key labels");
  return o;
}

std::string overlayText(const OverlayOptions& o) {
  const OverlayOptions d;
  std::vector<std::string> keys;
  if (o.colormap != d.colormap) keys.push_back("cmap=" + o.colormap);
  if (o.negativeColormap != d.negativeColormap) keys.push_back("neg-cmap=" + o.negativeColormap);
  if (o.threshold) keys.push_back("threshold=" + numberText(*o.threshold));
  if (o.negativeThreshold) keys.push_back("neg-threshold=" + numberText(*o.negativeThreshold));
  if (o.opacity != d.opacity) keys.push_back("opacity=" + numberText(o.opacity));
  if (o.sign != d.sign) keys.push_back("sign=" + nameOf(activitySignNames(), o.sign));
  if (o.thresholdMode != d.thresholdMode)
    keys.push_back("threshold-mode=" + nameOf(thresholdModeNames(), o.thresholdMode));
  if (o.blend != d.blend) keys.push_back("blend=" + nameOf(layerBlendNames(), o.blend));
  if (o.labels) {
    std::string labels = "labels";
    for (std::size_t i = 0; i < o.labelNames.size(); ++i)
      labels += (i == 0 ? "=" : ",") + o.labelNames[i];
    keys.push_back(labels);
  }
  if (o.outline) keys.push_back("outline");
  std::string text = o.path;
  for (std::size_t i = 0; i < keys.size(); ++i) text += (i == 0 ? ":" : ",") + keys[i];
  return text;
}

std::shared_ptr<const OverlayData> loadOverlay(const OverlayOptions& o, Warnings& warnings) {
  auto data = std::make_shared<OverlayData>();
  Warnings fileWarnings;
  if (o.labels) {
    if (o.memory)
      throw Error(std::string(kOption) + " " + o.path +
                  ": a label image is read from its file (its tables lie beside it)");
    LabelAtlas atlas = loadLabelAtlas(o.path, o.path, "", fileWarnings);
    data->volume = std::move(atlas.labels);
    for (float& v : data->volume.voxels)
      if (std::isnan(v)) v = 0;
    data->names = std::move(atlas.names);
    labelTablesOf(o.path, *data, fileWarnings);
  } else {
    io::NiftiHeader header;
    data->volume = loadStructuralVolume(
        o.memory ? io::NiftiSource(o.memory) : io::NiftiSource(o.path), fileWarnings, {}, &header);
    if (header.dim[0] > 3 && header.dim[4] > 1)
      throw Error(o.path + ": dim[4]: an overlay is one 3D map, this has " +
                  std::to_string(header.dim[4]) + " volumes");
    data->scale = statisticalMapScale(data->volume);
    data->cells = buildMacrocellGrid(data->volume, 8);
  }
  for (const std::string& w : fileWarnings) warnings.push_back("overlay: " + w);
  return data;
}

Volume labelOutline(const Volume& labels) {
  Volume out = labels;
  const auto& d = labels.grid.dims;
  const auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return labels.voxels[static_cast<std::size_t>(x + d[0] * (y + d[1] * z))];
  };
  for (std::int64_t z = 0; z < d[2]; ++z)
    for (std::int64_t y = 0; y < d[1]; ++y)
      for (std::int64_t x = 0; x < d[0]; ++x) {
        const float v = at(x, y, z);
        if (v == 0) continue;
        const bool edge =
            x == 0 || y == 0 || z == 0 || x == d[0] - 1 || y == d[1] - 1 || z == d[2] - 1;
        const bool inside = !edge && at(x - 1, y, z) == v && at(x + 1, y, z) == v &&
                            at(x, y - 1, z) == v && at(x, y + 1, z) == v && at(x, y, z - 1) == v &&
                            at(x, y, z + 1) == v;
        if (inside) out.voxels[static_cast<std::size_t>(x + d[0] * (y + d[1] * z))] = 0;
      }
  return out;
}

OverlayLayer makeOverlayLayer(const OverlayOptions& o, std::shared_ptr<const OverlayData> data,
                              OverlayResources& r) {
  r.data = std::move(data);
  const OverlayData& d = *r.data;
  OverlayLayer layer;
  layer.blend = o.blend;
  const std::string what = std::string(kOption) + " " + o.path;
  if (o.labels) {
    // Which labels show: every one present, or those named (by name or number).
    std::set<std::int64_t> shown;
    if (o.labelNames.empty()) {
      for (const auto& [label, colour] : d.colours) shown.insert(label);
    } else {
      for (const std::string& name : o.labelNames) {
        std::optional<std::int64_t> found;
        for (const auto& [label, n] : d.names)
          if (n == name) found = label;
        char* end = nullptr;
        const long long number = std::strtoll(name.c_str(), &end, 10);
        if (!found && *end == '\0' && d.colours.count(number)) found = number;
        if (!found) {
          std::string some;
          int listed = 0;
          for (auto it = d.names.begin(); it != d.names.end() && listed < 6; ++it, ++listed)
            some += (some.empty() ? "" : ", ") + it->second;
          throw Error(what + ": no label named '" + name + "'" +
                      (some.empty() ? std::string(" (the image has no label list)")
                                    : " (labels such as " + some + ")"));
        }
        shown.insert(*found);
      }
    }
    // Colour indices 1… in label order; the voxels of the other labels become 0.
    std::map<std::int64_t, int> indexOf;
    r.labelColours = {Rgb{}};
    for (const std::int64_t label : shown) {
      if (!d.colours.count(label)) continue;  // named, but in no voxel
      indexOf[label] = static_cast<int>(r.labelColours.size());
      r.labelColours.push_back(d.colours.at(label));
    }
    r.labelIndices = d.volume;
    for (float& v : r.labelIndices.voxels) {
      const auto it = indexOf.find(static_cast<std::int64_t>(v));
      v = it == indexOf.end() ? 0.0f : static_cast<float>(it->second);
    }
    if (o.outline) r.labelIndices = labelOutline(r.labelIndices);
    r.labelCells = buildMacrocellGrid(r.labelIndices, 8);
    layer.labels = &r.labelIndices;
    layer.labelColours = &r.labelColours;
    layer.labelOpacity = o.opacity;
    layer.cells = &r.labelCells;
    return layer;
  }
  r.colormap = loadColormap(o.colormap);
  const bool plusMinus = o.negativeColormap != "none";
  if (plusMinus) r.negativeColormap = loadColormap(o.negativeColormap);
  FunctionalLayer& f = layer.map;
  f.current = f.baseline = f.difference = &d.volume;
  f.activityCells = layer.cells = &d.cells;
  f.threshold = o.threshold.value_or(d.scale.threshold);
  f.negativeThreshold = o.negativeThreshold.value_or(f.threshold);
  f.maxMagnitude = std::max(d.scale.maxMagnitude, f.threshold * 1.5);
  if (!(f.maxMagnitude > 0)) f.maxMagnitude = 1;
  f.opacityScale = o.opacity;
  f.colormap = &r.colormap;
  f.negativeColormap = plusMinus ? &r.negativeColormap : nullptr;
  if (o.sign != ActivitySign::Both && !plusMinus)
    throw Error(what + ": sign=" + nameOf(activitySignNames(), o.sign) +
                " needs a negative colour map (neg-cmap is none)");
  showSigns(f, o.sign != ActivitySign::Negative, o.sign != ActivitySign::Positive);
  f.thresholdFloor = o.thresholdMode == ThresholdMode::Transparent ? kTransparentFloor : 1;
  return layer;
}

}  // namespace boldray::engine
