#pragma once
// One HTML file that is the web page (web/) with its engine (the single-thread WebAssembly
// build: a file has no cross-origin isolation) and a study's files inside it, opening from disk
// with no server and no network (`boldray export`, Python's `Study.to_html`).
//
// Binary parts (the .wasm, the .nii.gz files) are not base64 (a third larger): the page is
// windows-1252, where every byte is one character, and the bytes sit in <script> elements with
// the four that HTML would change or end an element on (NUL, CR, '<', and the escape byte itself)
// escaped as two bytes — 1.6 % larger for compressed data. Text parts are made ASCII (entities,
// \u escapes), so that their characters survive that encoding.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "boldray/engine/options.h"

namespace boldray::frontend {

/// What an exported page shows: its files and the words of `boldray render` for the view.
struct WebExport {
  struct Input {
    std::string name;  ///< the file's name as the page shows it
    std::vector<std::uint8_t> bytes;
  };
  Input anatomy;
  std::vector<Input> functional;          ///< none or one
  std::vector<Input> extraFiles;          ///< others the load words name (an events.tsv)
  std::vector<std::string> loadWords;     ///< e.g. --baseline 5 (frontend::parseLoadWords)
  std::vector<std::string> pictureWords;  ///< e.g. --azimuth 30 (frontend::parsePictureWords)
  std::string title = "boldray";
};

/// A study's file as the page takes it (a .nii or .nii.gz, bytes as they are). Throws for a
/// .hdr/.img pair (two files), saying so.
WebExport::Input webInputFromFile(const std::string& path);
/// An image in memory (a NIfTI header and its voxels, as Python hands them over), gzipped.
WebExport::Input webInputFromMemory(const std::string& name, std::span<const std::uint8_t> header,
                                    std::span<const std::uint8_t> voxels);

/// The site scripts/web.sh builds: $BOLDRAY_WEB_SITE, else this build's `build-web/site`.
/// Throws Error saying how to build it when its files are missing.
std::string webSiteFolder();

/// What of `load` the words alone cannot carry into the page: the events file (added to
/// `extraFiles`, the words' --events naming it) and a TR given instead of the header's (--tr).
void addLoadInputs(const engine::LoadOptions& load, WebExport& page);

/// The page as one HTML file, from `site`'s files.
std::string exportedPage(const std::string& site, const WebExport& page);

/// `bytes` as text that an HTML <script> element of a windows-1252 page keeps exactly.
std::string scriptSafeBytes(std::span<const std::uint8_t> bytes);

}  // namespace boldray::frontend
