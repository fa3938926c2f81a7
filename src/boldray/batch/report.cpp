#include "boldray/batch/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "boldray/io/file_bytes.h"
#include "boldray/util/html.h"

namespace boldray::batch {
using nlohmann::json;
namespace {

// Hand-written rather than a template engine: Debian 12 packages none for C++ (inja, mustache
// are not in bookworm), and the page is one table.
constexpr const char* kStyle = R"(
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; background: #fafafa; }
h1 { font-size: 1.5em; margin: 0 0 .2em; }
.summary { color: #555; margin: 0 0 1em; }
.summary b.failed { color: #b00020; }
table { border-collapse: collapse; background: #fff; }
th, td { border: 1px solid #ddd; padding: 6px; vertical-align: top; text-align: left; }
th { background: #f0f0f0; position: sticky; top: 0; }
tr.failed td.run { border-left: 4px solid #b00020; }
tr.ok td.run { border-left: 4px solid #2e7d32; }
td.run { white-space: nowrap; }
td.run .id { font-family: ui-monospace, monospace; font-size: 12px; color: #555; }
img, video { display: block; background: #000; }
.header { font-size: 12px; min-width: 14em; }
.header dt { font-weight: 600; margin-top: .3em; }
.header dd { margin: 0; }
.warnings { color: #8a5a00; font-size: 12px; padding-left: 1.2em; margin: 0; }
.error { color: #b00020; font-weight: 600; max-width: 28em; }
code { font-size: 12px; }
)";

std::string numberText(double v) {
  std::ostringstream out;
  out << std::round(v * 1000) / 1000;
  return out.str();
}

/// "64×64×32 × 80": the grid, and the time points of a run.
/// The last part of a path.
std::string fileNameOf(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string dimsText(const json& dims) {
  std::string out;
  for (std::size_t i = 0; i < dims.size() && i < 3; ++i)
    out += (i ? "×" : "") + std::to_string(dims[i].get<long long>());
  if (dims.size() > 3) out += " × " + std::to_string(dims[3].get<long long>());
  return out;
}

std::string spacingText(const json& pixdim) {
  std::string out;
  for (std::size_t i = 0; i < pixdim.size() && i < 3; ++i)
    out += (i ? "×" : "") + numberText(pixdim[i].get<double>());
  return out + " mm";
}

/// One file's header as a definition: dims, voxel size, datatype, orientation, transform
/// source (and the TR for the run).
std::string headerHtml(const char* label, const json& header, const json& record, bool bold) {
  std::string out = std::string("<dt>") + label + "</dt><dd>";
  if (header.is_null()) return out + "none</dd>";
  if (header.contains("error"))
    return out + "<span class=\"error\">" + htmlEscaped(header["error"].get<std::string>()) +
           "</span></dd>";
  out += dimsText(header["dims"]) + ", " + spacingText(header["pixdim"]) + ", " +
         htmlEscaped(header["datatype"].get<std::string>()) + "<br>" +
         htmlEscaped(header["orientation"].get<std::string>()) + " from the " +
         htmlEscaped(header["transform_source"].get<std::string>());
  if (bold && record.contains("tr_s")) {
    const std::string source = record.value("tr_source", "");
    out += "<br>TR " + (source == "none" ? std::string("unknown")
                                         : numberText(record["tr_s"].get<double>()) + " s (" +
                                               htmlEscaped(source) + ")");
  }
  return out + "</dd>";
}

std::string mediaCell(const json& outputs, const std::string& name, const ReportInput& input,
                      const std::string& id) {
  if (!outputs.contains(name)) return "<td>–</td>";
  const std::string src = htmlEscaped(outputs[name].get<std::string>());
  const int width = 160;
  const int height = std::max(
      1, static_cast<int>(std::lround(160.0 * input.imageHeight / std::max(1, input.imageWidth))));
  const std::string size =
      " width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) + "\"";
  if (src.size() > 4 && src.compare(src.size() - 4, 4, ".mp4") == 0) {
    // The combined picture until the movie plays: a still worth looking at, not a black box.
    const std::string poster =
        outputs.contains("combined")
            ? " poster=\"" + htmlEscaped(outputs["combined"].get<std::string>()) + "\""
            : "";
    return "<td><video src=\"" + src + "\"" + poster + size +
           " controls loop muted playsinline preload=\"metadata\"></video></td>";
  }
  return "<td><a href=\"" + src + "\"><img src=\"" + src + "\"" + size + " alt=\"" + name +
         " view of " + htmlEscaped(id) + "\" loading=\"lazy\"></a></td>";
}

/// A model's clusters: size, peak z and p, where, and the atlas's label at the peak.
std::string modelClustersHtml(const json& table) {
  if (!table.is_object() || table["clusters"].empty()) return "";
  std::string html =
      "<dt>Clusters</dt><dd><table class=\"clusters\"><tr><th>voxels</th><th>peak "
      "z</th><th>p</th><th>peak (mm)</th><th>label</th></tr>";
  for (const json& c : table["clusters"]) {
    const json& mm = c["peak_mm"];
    char where[96];
    std::snprintf(where, sizeof where, "%.0f, %.0f, %.0f", mm[0].get<double>(), mm[1].get<double>(),
                  mm[2].get<double>());
    char p[32];
    std::snprintf(p, sizeof p, "%.2g", c.value("peak_p", 1.0));
    html += "<tr><td>" + std::to_string(c["voxels"].get<long long>()) + "</td><td>" +
            numberText(std::round(c["peak_value"].get<double>() * 100) / 100) + "</td><td>" + p +
            "</td><td>" + where + "</td><td>" + htmlEscaped(c.value("peak_label", "")) +
            "</td></tr>";
  }
  return html + "</table></dd>";
}

std::string rowHtml(const json& r, const ReportInput& input) {
  const std::string id = r.value("id", "");
  const bool ok = r.value("status", "") == "ok";
  std::string row = "<tr id=\"" + htmlEscaped(id) + "\" class=\"" + (ok ? "ok" : "failed") +
                    "\">\n<td class=\"run\"><b>sub-" + htmlEscaped(r.value("subject", "")) + "</b>";
  for (const char* key : {"session", "task", "run"}) {
    const std::string v = r.value(key, "");
    if (!v.empty()) row += "<br>" + std::string(key) + " " + htmlEscaped(v);
  }
  row += "<br><span class=\"id\">" + htmlEscaped(id) + "</span>";
  const json outputs = r.value("outputs", json::object());
  if (outputs.contains("interactive"))
    row += "<br><a href=\"" + htmlEscaped(outputs["interactive"].get<std::string>()) +
           "\">interactive 3D view</a>";
  row += "</td>\n";
  for (const char* name : {"structural", "functional", "combined", "turntable", "time"})
    row += mediaCell(outputs, name, input, id);
  row += "\n<td class=\"header\"><dl>" +
         headerHtml("BOLD", r.value("bold_header", json()), r, true) +
         headerHtml("T1w", r.value("anat_header", json()), r, false);
  if (r.contains("baseline"))
    row += "<dt>Baseline</dt><dd>" + htmlEscaped(r["baseline"].get<std::string>()) + "</dd>";
  if (r.contains("model"))
    row += "<dt>Model</dt><dd>" + htmlEscaped(r["model"].get<std::string>()) + "</dd>" +
           modelClustersHtml(r.value("model_clusters", json()));
  if (r.contains("time_point"))
    row += "<dt>Pictures at</dt><dd>time point " + numberText(r["time_point"].get<double>()) +
           ", threshold " + numberText(r["threshold"].get<double>()) + "</dd>";
  row += "</dl></td>\n<td>";
  if (!ok) row += "<p class=\"error\">Failed: " + htmlEscaped(r.value("error", "unknown")) + "</p>";
  const json warnings = r.value("warnings", json::array());
  if (!warnings.empty()) {
    row += "<ul class=\"warnings\">";
    for (const json& w : warnings) row += "<li>" + htmlEscaped(w.get<std::string>()) + "</li>";
    row += "</ul>";
  }
  return row + "</td>\n</tr>\n";
}

/// The group level, above the runs: its picture, what it is, its clusters and its maps.
std::string groupHtml(const ReportInput& input) {
  if (!input.group) return "";
  const GroupLevel& g = *input.group;
  std::string html = "<section class=\"group\">\n<h2>Group level: " + htmlEscaped(g.contrast) +
                     "</h2>\n<p><img src=\"" + htmlEscaped(g.picture) + "\" alt=\"group z map\" " +
                     "width=\"" + std::to_string(input.imageWidth) + "\" height=\"" +
                     std::to_string(input.imageHeight) + "\"></p>\n<p>" + htmlEscaped(g.summary) +
                     "</p>\n<dl>" + modelClustersHtml(json::parse(g.clustersJson)) + "</dl>\n<p>";
  for (std::size_t i = 0; i < g.maps.size(); ++i)
    html += std::string(i ? " · " : "Maps: ") + "<a href=\"" + htmlEscaped(g.maps[i]) + "\">" +
            htmlEscaped(fileNameOf(g.maps[i])) + "</a>";
  return html + "</p>\n</section>\n";
}

void writeText(const std::string& path, const std::string& text) {
  io::writeFileAtomically(path, text);
}

}  // namespace

void writeReport(const std::string& outDir, const ReportInput& input) {
  json records = json::array();
  int failed = 0, warned = 0;
  std::string rows;
  for (const std::string& text : input.records) {
    const json r = json::parse(text);
    failed += r.value("status", "") != "ok";
    warned += !r.value("warnings", json::array()).empty();
    rows += rowHtml(r, input);
    records.push_back(r);
  }
  const std::string name = htmlEscaped(input.datasetName);
  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>boldray QC: " +
      name + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<h1>" + name +
      "</h1>\n<p class=\"summary\">" + std::to_string(input.records.size()) +
      (input.records.size() == 1 ? " run of <code>" : " runs of <code>") +
      htmlEscaped(input.datasetPath) + "</code> · ";
  page += failed ? "<b class=\"failed\">" + std::to_string(failed) + " failed</b>"
                 : std::string("none failed");
  page += " · " + std::to_string(warned) + " with warnings<br>Options: <code>" +
          htmlEscaped(input.options.empty() ? "(defaults)" : input.options) +
          "</code> · <a href=\"report.json\">report.json</a></p>\n" + groupHtml(input) +
          "<table>\n<thead><tr><th>Run</th>"
          "<th>Structural</th><th>Functional</th><th>Combined</th><th>Turntable</th>"
          "<th>Time series</th><th>Header</th><th>Warnings</th></tr></thead>\n<tbody>\n" +
          rows + "</tbody>\n</table>\n</body>\n</html>\n";
  writeText(outDir + "/report.json", records.dump(2) + "\n");
  writeText(outDir + "/index.html", page);
}

}  // namespace boldray::batch
