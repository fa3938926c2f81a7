#include "boldray/appearance/colormap.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "boldray/util/build_paths.h"
#include "boldray/util/error.h"

namespace boldray {
namespace fs = std::filesystem;

std::string_view colormapKindName(ColormapKind kind) {
  switch (kind) {
    case ColormapKind::Unspecified:
      return "unspecified";
    case ColormapKind::Sequential:
      return "sequential";
    case ColormapKind::Diverging:
      return "diverging";
    case ColormapKind::Cyclic:
      return "cyclic";
    case ColormapKind::Rainbow:
      return "rainbow";
  }
  return "?";
}

namespace {

/// The file's "kind", "lightness" and "source" keys (all optional).
ColormapInfo infoOf(const nlohmann::json& j, const std::string& path) {
  ColormapInfo info;
  auto text = [&](const char* key) -> std::string {
    if (!j.contains(key)) return {};
    if (!j[key].is_string()) throwFileError(path, key, "must be a string");
    return j[key].get<std::string>();
  };
  const std::string kind = text("kind");
  bool known = kind.empty();
  for (ColormapKind k : {ColormapKind::Sequential, ColormapKind::Diverging, ColormapKind::Cyclic,
                         ColormapKind::Rainbow})
    if (kind == colormapKindName(k)) info.kind = k, known = true;
  if (!known)
    throwFileError(path, "kind", "'" + kind + "' is not sequential, diverging, cyclic or rainbow");
  const std::string lightness = text("lightness");
  if (lightness == "increasing")
    info.lightness = Lightness::Increasing;
  else if (lightness == "decreasing")
    info.lightness = Lightness::Decreasing;
  else if (!lightness.empty())
    throwFileError(path, "lightness", "'" + lightness + "' is not increasing or decreasing");
  info.source = text("source");
  return info;
}

}  // namespace

Colormap::Colormap(std::string name, std::array<Rgb, kEntries> table)
    : name_(std::move(name)), table_(table) {}

Colormap Colormap::fromControlPoints(std::string name, const std::vector<double>& positions,
                                     const std::vector<std::array<double, 3>>& colours) {
  if (positions.size() < 2 || positions.size() != colours.size())
    throw Error("colour map " + name + ": needs at least two control points, one colour each");
  for (std::size_t i = 1; i < positions.size(); ++i)
    if (!(positions[i] > positions[i - 1]))
      throw Error("colour map " + name + ": control point positions must increase");
  std::array<Rgb, kEntries> table{};
  for (int e = 0; e < kEntries; ++e) {
    const double x = std::clamp(static_cast<double>(e), positions.front(), positions.back());
    std::size_t k = 1;
    while (k + 1 < positions.size() && positions[k] < x) ++k;
    const double f = (x - positions[k - 1]) / (positions[k] - positions[k - 1]);
    const auto& a = colours[k - 1];
    const auto& b = colours[k];
    table[e] = {static_cast<float>((a[0] + (b[0] - a[0]) * f) / 255.0),
                static_cast<float>((a[1] + (b[1] - a[1]) * f) / 255.0),
                static_cast<float>((a[2] + (b[2] - a[2]) * f) / 255.0)};
  }
  return Colormap(std::move(name), table);
}

Rgb Colormap::lookup(double t) const {
  const double x = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (kEntries - 1);
  const int i = std::min(static_cast<int>(x), kEntries - 2);
  const auto f = static_cast<float>(x - i);
  const Rgb& a = table_[i];
  const Rgb& b = table_[i + 1];
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

std::vector<std::string> dataDirectories() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("BOLDRAY_DATA_DIR"); env && *env) dirs.emplace_back(env);
  // Beside the binary that holds this code: the executable, or libboldray.so inside another
  // program (a consumer, Python), where /proc/self/exe names that program instead.
  Dl_info self{};
  if (dladdr(reinterpret_cast<void*>(&dataDirectories), &self) && self.dli_fname) {
    std::error_code ec;
    const fs::path binary = fs::canonical(self.dli_fname, ec);
    if (!ec) dirs.push_back((binary.parent_path().parent_path() / "share" / "boldray").string());
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share" / "boldray").string());
  dirs.emplace_back(build::sourceDataDir());
  dirs.emplace_back(build::installDataDir());  // the configured prefix, for a moved binary
  return dirs;
}

Colormap loadColormapFile(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  if (!in) throwFileError(path, "", "cannot open colour map");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    // Its position, not its message: that quotes the bytes read, which need not be text.
    throwFileError(path, "", "not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::exception& e) {  // a number out of range, say
    throwFileError(path, "", "not valid JSON (nlohmann::json error " + std::to_string(e.id) + ")");
  }
  for (const char* key : {"R", "G", "B"})
    if (!j.contains(key) || !j[key].is_array())
      throwFileError(path, key, "missing or not an array of numbers");
  ColormapInfo info = infoOf(j, path);
  try {
    const auto r = j["R"].get<std::vector<double>>();
    const auto g = j["G"].get<std::vector<double>>();
    const auto b = j["B"].get<std::vector<double>>();
    std::vector<double> positions;
    if (j.contains("I")) {
      positions = j["I"].get<std::vector<double>>();
    } else {  // evenly spaced when the file gives no positions
      for (std::size_t i = 0; i < r.size(); ++i)
        positions.push_back(r.size() > 1 ? 255.0 * static_cast<double>(i) / (r.size() - 1) : 0);
    }
    if (g.size() != r.size() || b.size() != r.size() || positions.size() != r.size())
      throwFileError(path, "I", "R, G, B and I must have the same number of entries");
    std::vector<std::array<double, 3>> colours;
    for (std::size_t i = 0; i < r.size(); ++i) colours.push_back({r[i], g[i], b[i]});
    Colormap map = Colormap::fromControlPoints(name, positions, colours);
    map.setInfo(std::move(info));
    return map;
  } catch (const nlohmann::json::exception& e) {
    throwFileError(path, "", std::string("entries must be numbers: ") + e.what());
  } catch (const Error& e) {
    throwFileError(path, "", e.what());
  }
}

Colormap loadColormap(const std::string& name) {
  if (name.size() > 5 && name.ends_with(".json")) return loadColormapFile(name, name);
  const bool safeName = !name.empty() && name.find_first_of("/\\") == std::string::npos &&
                        name.find("..") == std::string::npos;
  if (safeName)
    for (const std::string& dir : dataDirectories()) {
      const fs::path path = fs::path(dir) / "colormaps" / (name + ".json");
      if (fs::is_regular_file(path)) return loadColormapFile(path.string(), name);
    }
  std::string known;
  for (const std::string& n : availableColormaps()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown colour map '" + name + "' (available: " +
              (known.empty() ? "none found; set BOLDRAY_DATA_DIR" : known) + ")");
}

std::vector<std::string> availableColormaps() {
  std::set<std::string> names;
  for (const std::string& dir : dataDirectories()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(fs::path(dir) / "colormaps", ec))
      if (entry.path().extension() == ".json") names.insert(entry.path().stem().string());
  }
  std::vector<std::string> sorted(names.begin(), names.end());
  // As a person reads a list: "batlow, Blues_r, bone", not the capitals first.
  auto lower = [](std::string text) {
    for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
  };
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](const std::string& a, const std::string& b) { return lower(a) < lower(b); });
  return sorted;
}

}  // namespace boldray
