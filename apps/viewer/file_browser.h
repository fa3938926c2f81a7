#pragma once
// A file dialog drawn with Dear ImGui: Debian's ImGui has none and a native dialog would add a
// toolkit (GTK) for one window, so this lists a folder with std::filesystem — NIfTI files and
// folders only, a path field to type or paste into.

#include <optional>
#include <string>
#include <vector>

namespace boldray::viewer {

class FileBrowser {
 public:
  /// Opens the dialog titled `title` (also its ImGui id) in `directory`.
  void open(const std::string& title, const std::string& directory);
  /// Draws the dialog when open; returns the chosen file once.
  std::optional<std::string> draw();

 private:
  void list(const std::string& directory);

  std::string title_;
  std::string directory_;
  std::vector<std::pair<std::string, bool>> entries_;  // name, is a folder
  std::string error_;
  char typed_[1024] = {};
  bool openRequested_ = false;
};

/// True for names NIfTI files have: .nii, .nii.gz, .hdr, .img.
bool isNiftiName(const std::string& name);

}  // namespace boldray::viewer
