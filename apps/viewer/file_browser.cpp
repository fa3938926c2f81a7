#include "file_browser.h"

#include <imgui.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace boldray::viewer {
namespace fs = std::filesystem;

bool isNiftiName(const std::string& name) {
  for (const char* ext : {".nii", ".nii.gz", ".hdr", ".img"}) {
    const std::size_t n = std::strlen(ext);
    if (name.size() > n && name.compare(name.size() - n, n, ext) == 0) return true;
  }
  return false;
}

void FileBrowser::open(const std::string& title, const std::string& directory) {
  title_ = title;
  list(directory);
  openRequested_ = true;
}

void FileBrowser::list(const std::string& directory) {
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(fs::path(directory), ec);
  std::vector<std::pair<std::string, bool>> entries;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code typeError;
    const bool folder = it->is_directory(typeError);
    if (folder || isNiftiName(name)) entries.emplace_back(name, folder);
  }
  if (ec) {
    error_ = dir.string() + ": " + ec.message();
    return;
  }
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second : a.first < b.first;  // folders first
  });
  error_.clear();
  directory_ = dir.string();
  entries_ = std::move(entries);
  std::snprintf(typed_, sizeof typed_, "%s/", directory_.c_str());
}

std::optional<std::string> FileBrowser::draw() {
  if (openRequested_) {
    ImGui::OpenPopup(title_.c_str());
    openRequested_ = false;
  }
  std::optional<std::string> chosen;
  ImGui::SetNextWindowSize(ImVec2(560, 420), ImGuiCond_Appearing);
  if (!ImGui::BeginPopupModal(title_.c_str(), nullptr)) return chosen;
  ImGui::TextUnformatted(directory_.c_str());
  if (ImGui::Button("Up")) list((fs::path(directory_) / "..").string());
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", error_.c_str());
  ImGui::BeginChild("entries", ImVec2(0, -ImGui::GetFrameHeightWithSpacing() * 2), true);
  std::string enter;
  for (const auto& [name, folder] : entries_) {
    const std::string label = folder ? name + "/" : name;
    if (ImGui::Selectable(label.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
      if (folder) {
        enter = name;
      } else {
        std::snprintf(typed_, sizeof typed_, "%s", (fs::path(directory_) / name).c_str());
        if (ImGui::IsMouseDoubleClicked(0)) chosen = typed_;
      }
    }
  }
  ImGui::EndChild();
  if (!enter.empty()) list((fs::path(directory_) / enter).string());
  ImGui::SetNextItemWidth(-120);
  const bool typedEnter =
      ImGui::InputText("##path", typed_, sizeof typed_, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if (ImGui::Button("Open") || typedEnter) {
    std::error_code ec;
    if (fs::is_directory(typed_, ec))
      list(typed_);
    else
      chosen = typed_;
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  if (chosen) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
  return chosen;
}

}  // namespace boldray::viewer
