#include "boldray/frontend/web_export.h"

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "boldray/engine/overlays.h"
#include "boldray/frontend/command_line.h"
#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_writer.h"
#include "boldray/util/build_paths.h"
#include "boldray/util/error.h"
#include "boldray/util/html.h"

namespace boldray::frontend {
namespace {

constexpr std::uint8_t kEscape = 0x1B;

std::string readText(const std::filesystem::path& path) {
  return io::readTextFile(path.string(), "the web build's page");
}

/// Calls `emit(codePoint)` for each UTF-8 sequence of `text` (ASCII bytes included).
template <typename Emit>
void forEachCodePoint(const std::string& text, Emit&& emit) {
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const int length = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    std::uint32_t cp = length == 1 ? c : c & (0x3F >> (length - 1));
    for (int k = 1; k < length && i + static_cast<std::size_t>(k) < text.size(); ++k)
      cp = (cp << 6) | (static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]) & 0x3F);
    emit(cp);
    i += static_cast<std::size_t>(length);
  }
}

/// HTML text with every non-ASCII character as a numeric entity.
std::string asciiHtml(const std::string& text) {
  std::string out;
  forEachCodePoint(text, [&](std::uint32_t cp) {
    if (cp < 0x80)
      out += static_cast<char>(cp);
    else
      out += "&#" + std::to_string(cp) + ";";
  });
  return out;
}

/// JavaScript with every non-ASCII character as a \u escape (they are in strings and comments),
/// and the two sequences that would end or confuse a <script> element broken up.
std::string asciiScript(const std::string& text) {
  std::string out;
  char unit[8];
  forEachCodePoint(text, [&](std::uint32_t cp) {
    if (cp < 0x80) return void(out += static_cast<char>(cp));
    const auto put = [&](std::uint32_t u) {
      std::snprintf(unit, sizeof unit, "\\u%04X", static_cast<unsigned>(u));
      out += unit;
    };
    if (cp < 0x10000) return put(cp);
    put(0xD800 + ((cp - 0x10000) >> 10));
    put(0xDC00 + ((cp - 0x10000) & 0x3FF));
  });
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"</script", "<\\/script"}, {"<!--", "<\\!--"}})
    for (std::size_t at = 0; (at = out.find(from, at)) != std::string::npos; at += to.size())
      out.replace(at, from.size(), to);
  return out;
}

/// `text` with the first `from` replaced, which the page must have.
void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw Error("web export: the page has no '" + from + "'");
  text.replace(at, from.size(), to);
}

std::string bytesElement(const std::string& id, std::span<const std::uint8_t> bytes) {
  return "<script type=\"application/octet-stream\" id=\"" + id + "\">" + scriptSafeBytes(bytes) +
         "</script>\n";
}

}  // namespace

std::string scriptSafeBytes(std::span<const std::uint8_t> bytes) {
  std::string out;
  out.reserve(bytes.size() + bytes.size() / 50 + 16);
  for (const std::uint8_t b : bytes) {
    switch (b) {
      case 0x00:
        out += static_cast<char>(kEscape), out += '0';
        break;
      case 0x0D:
        out += static_cast<char>(kEscape), out += 'r';
        break;
      case '<':
        out += static_cast<char>(kEscape), out += 'l';
        break;
      case kEscape:
        out += static_cast<char>(kEscape), out += 'e';
        break;
      default:
        out += static_cast<char>(b);
    }
  }
  return out;
}

WebExport::Input webInputFromFile(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".hdr" || ext == ".img" || name.ends_with(".img.gz"))
    throw Error(path +
                ": a .hdr/.img pair is two files; the page takes one: convert it to .nii.gz "
                "first (e.g. nibabel's nib-convert)");
  const auto mapped = io::mapFile(path);
  if (!mapped) throw Error(path + ": cannot be read");
  return {name, std::vector<std::uint8_t>(mapped->data, mapped->data + mapped->size)};
}

WebExport::Input webInputFromMemory(const std::string& name, std::span<const std::uint8_t> header,
                                    std::span<const std::uint8_t> voxels) {
  std::vector<std::uint8_t> file(header.begin(), header.end());
  file.insert(file.end(), voxels.begin(), voxels.end());
  return {name, io::gzipCompress(file, 6)};
}

void addLoadInputs(const engine::LoadOptions& load, WebExport& page) {
  // Sets `flag`'s value among the load words, adding the pair when it is missing.
  const auto set = [&](const std::string& flag, const std::string& value) {
    auto& words = page.loadWords;
    for (std::size_t i = 0; i + 1 < words.size(); ++i)
      if (words[i] == flag) return void(words[i + 1] = value);
    words.insert(words.end(), {flag, value});
  };
  if (!load.eventsPath.empty()) {
    const auto mapped = io::mapFile(load.eventsPath);
    if (!mapped) throw Error(load.eventsPath + ": cannot read the events file");
    const std::string name = std::filesystem::path(load.eventsPath).filename().string();
    page.extraFiles.push_back({name, {mapped->data, mapped->data + mapped->size}});
    set("--events", name);  // the page's engine finds it beside the run
  }
  if (!load.opacityMapPath.empty()) {
    page.extraFiles.push_back(webInputFromFile(load.opacityMapPath));
    set("--opacity-from", page.extraFiles.back().name);
  }
  if (load.repetitionTimeSeconds) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", *load.repetitionTimeSeconds);
    set("--tr", text);
  }
}

std::string webSiteFolder() {
  const char* env = std::getenv("BOLDRAY_WEB_SITE");
  const std::string site = env && *env ? env : build::webSiteDir();
  for (const char* file : {"index.html", "app.js", "engine_worker.js", "style.css",
                           "wasm-st/boldray.js", "wasm-st/boldray.wasm"})
    if (!std::filesystem::is_regular_file(std::filesystem::path(site) / file))
      throw Error("the web page is not built (" + site + "/" + file +
                  " is missing): run `bash scripts/web.sh build`, or set BOLDRAY_WEB_SITE to a "
                  "site it built");
  return site;
}

std::string exportedPage(const std::string& siteText, const WebExport& e) {
  const std::filesystem::path site = siteText;
  std::string page = readText(site / "index.html");
  const std::string wasmText = readText(site / "wasm-st/boldray.wasm");
  const std::span<const std::uint8_t> wasm{reinterpret_cast<const std::uint8_t*>(wasmText.data()),
                                           wasmText.size()};
  nlohmann::json config{{"anat", {{"name", e.anatomy.name}, {"element", "boldray-anat"}}},
                        {"func", nullptr},
                        {"loadWords", e.loadWords},
                        {"pictureWords", e.pictureWords}};
  std::string payload = "<script type=\"text/plain\" id=\"boldray-engine\">" +
                        asciiScript(readText(site / "wasm-st/boldray.js") + "\n" +
                                    readText(site / "engine_worker.js")) +
                        "</script>\n" + bytesElement("boldray-wasm", wasm) +
                        bytesElement("boldray-anat", e.anatomy.bytes);
  if (!e.functional.empty()) {
    config["func"] = {{"name", e.functional[0].name}, {"element", "boldray-func"}};
    payload += bytesElement("boldray-func", e.functional[0].bytes);
  }
  // The overlay layers the picture words name, each file inside (a label image with the tables
  // beside it that the engine reads), under the text the words give its file.
  config["layers"] = nlohmann::json::array();
  for (const engine::OverlayOptions& overlay :
       parsePictureWords(e.pictureWords).appearance.overlays) {
    nlohmann::json files = nlohmann::json::array();
    std::vector<std::string> paths{overlay.path};
    if (overlay.labels)
      for (const std::string& table : engine::labelTablesBeside(overlay.path))
        paths.push_back(table);
    for (const std::string& path : paths) {
      const std::string id = "boldray-layer-" + std::to_string(config["layers"].size()) + "-" +
                             std::to_string(files.size());
      const WebExport::Input input = webInputFromFile(path);
      files.push_back({{"name", input.name}, {"element", id}});
      payload += bytesElement(id, input.bytes);
    }
    config["layers"].push_back({{"source", overlay.path}, {"files", files}});
  }
  config["extras"] = nlohmann::json::array();
  for (std::size_t i = 0; i < e.extraFiles.size(); ++i) {
    const std::string id = "boldray-extra-" + std::to_string(i);
    config["extras"].push_back({{"name", e.extraFiles[i].name}, {"element", id}});
    payload += bytesElement(id, e.extraFiles[i].bytes);
  }
  // JSON inside a script: ASCII, and no '<' that could end it (file names are the user's).
  std::string json = config.dump(-1, ' ', true);
  for (std::size_t at = 0; (at = json.find('<', at)) != std::string::npos;)
    json.replace(at, 1, "\\u003c");
  payload += "<script>window.BOLDRAY_EMBEDDED = " + json + ";</script>\n";
  replaceOnce(page, "<meta charset=\"utf-8\">", "<meta charset=\"windows-1252\">");
  replaceOnce(page, "<title>boldray</title>", "<title>" + htmlEscaped(e.title) + "</title>");
  replaceOnce(page, "<link rel=\"stylesheet\" href=\"style.css\">",
              "<style>" + asciiHtml(readText(site / "style.css")) + "</style>");
  page = asciiHtml(page);
  replaceOnce(page, "<script src=\"app.js\"></script>",
              payload + "<script>" + asciiScript(readText(site / "app.js")) + "</script>");
  return page;
}

}  // namespace boldray::frontend
