#include "boldray/batch/bids_dataset.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "boldray/util/error.h"

namespace boldray::batch {
namespace fs = std::filesystem;
namespace {

/// A BIDS file name split into its entities (`sub-01_task-motor_bold.nii.gz`: sub=01,
/// task=motor), suffix (bold) and extension (.nii.gz).
struct BidsName {
  std::vector<std::pair<std::string, std::string>> entities;
  std::string suffix, extension;

  std::string get(const std::string& key) const {
    for (const auto& [k, v] : entities)
      if (k == key) return v;
    return "";
  }
  bool has(const std::string& key) const {
    return std::any_of(entities.begin(), entities.end(),
                       [&](const auto& e) { return e.first == key; });
  }
  /// The entities joined again, without those in `drop` (a raw file's stem from a derivative's).
  std::string stem(const std::set<std::string>& drop = {}) const {
    std::string out;
    for (const auto& [k, v] : entities)
      if (!drop.count(k)) out += (out.empty() ? "" : "_") + k + "-" + v;
    return out;
  }
};

std::optional<BidsName> parseBidsName(const std::string& fileName) {
  BidsName name;
  std::string base = fileName;
  for (const char* ext : {".nii.gz", ".nii", ".json", ".tsv"}) {
    const std::string e = ext;
    if (base.size() > e.size() && base.compare(base.size() - e.size(), e.size(), e) == 0) {
      name.extension = e;
      base.resize(base.size() - e.size());
      break;
    }
  }
  if (name.extension.empty()) return std::nullopt;
  std::stringstream parts(base);
  std::string part;
  std::vector<std::string> pieces;
  while (std::getline(parts, part, '_')) pieces.push_back(part);
  if (pieces.size() < 2) return std::nullopt;
  name.suffix = pieces.back();
  pieces.pop_back();
  for (const std::string& p : pieces) {
    const auto dash = p.find('-');
    if (dash == std::string::npos || dash == 0 || dash + 1 == p.size()) return std::nullopt;
    name.entities.emplace_back(p.substr(0, dash), p.substr(dash + 1));
  }
  return name;
}

bool isNifti(const BidsName& n) {
  return n.extension == ".nii.gz" || n.extension == ".nii";
}

/// Sorted entries of `dir` whose names start with `prefix` and that are folders (or files).
std::vector<fs::path> listed(const fs::path& dir, const std::string& prefix, bool folders) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) == 0 && it->is_directory(ec) == folders) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The T1w of a folder for `space` (empty: raw), or empty. Several: the first, with a warning.
std::string anatomyIn(const fs::path& anatDir, const std::string& space,
                      std::vector<std::string>& warnings) {
  std::vector<fs::path> exact, fallback;
  for (const fs::path& p : listed(anatDir, "sub-", false)) {
    const auto n = parseBidsName(p.filename().string());
    if (!n || n->suffix != "T1w" || !isNifti(*n)) continue;
    if (space.empty()) {
      if (!n->has("space") && !n->has("desc")) exact.push_back(p);
    } else if (n->get("desc") == "preproc") {
      // fMRIPrep's T1w-space anatomy carries no space entity.
      if (n->get("space") == space) exact.push_back(p);
      if (!n->has("space") && space == "T1w") fallback.push_back(p);
    }
  }
  const std::vector<fs::path>& found = exact.empty() ? fallback : exact;
  if (found.empty()) return "";
  if (found.size() > 1)
    warnings.push_back(std::to_string(found.size()) + " T1w images in " + anatDir.string() +
                       ": using " + found.front().filename().string());
  return found.front().string();
}

/// RepetitionTime from the sidecars that apply, the most specific last (BIDS inheritance).
std::optional<double> sidecarTr(const std::vector<fs::path>& sidecars, std::string& used,
                                std::vector<std::string>& warnings) {
  std::optional<double> tr;
  for (const fs::path& p : sidecars) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    std::ifstream in(p);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      warnings.push_back(p.string() + ": not a JSON object (sidecar ignored)");
      continue;
    }
    used = p.string();
    if (!j.contains("RepetitionTime")) continue;
    const nlohmann::json& value = j["RepetitionTime"];
    if (!value.is_number() || value.get<double>() <= 0 || value.get<double>() > 1e4) {
      warnings.push_back(p.string() + ": RepetitionTime " + value.dump() +
                         " is not a time in seconds (ignored)");
      continue;
    }
    tr = value.get<double>();
  }
  return tr;
}

std::string firstExisting(const std::vector<fs::path>& candidates) {
  std::error_code ec;
  for (const fs::path& p : candidates)
    if (fs::is_regular_file(p, ec)) return p.string();
  return "";
}

std::string withoutPrefix(std::string label, const std::string& prefix) {
  if (label.rfind(prefix, 0) == 0) label.erase(0, prefix.size());
  return label;
}

std::string joined(const std::set<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out.empty() ? "none" : out;
}

/// A raw dataset's events and sidecars are beside its BOLD files; a derivative's are in the raw
/// dataset, by convention two levels up (`RAW/derivatives/fmriprep`).
struct Roots {
  fs::path dataset, raw;
};

void addRun(const Roots& roots, const fs::path& subjectDir, const fs::path& sessionDir,
            const fs::path& bold, const BidsName& name, const std::string& space,
            std::vector<BidsRun>& runs) {
  BidsRun run;
  run.boldPath = bold.string();
  run.id = name.stem();
  run.subject = name.get("sub");
  run.session = name.get("ses");
  run.task = name.get("task");
  run.run = name.get("run");
  // The anatomy: this session's, else the subject's, else another session's (with a warning).
  run.anatPath = anatomyIn(sessionDir / "anat", space, run.warnings);
  if (run.anatPath.empty() && sessionDir != subjectDir)
    run.anatPath = anatomyIn(subjectDir / "anat", space, run.warnings);
  if (run.anatPath.empty())
    for (const fs::path& other : listed(subjectDir, "ses-", true))
      if (run.anatPath = anatomyIn(other / "anat", space, run.warnings); !run.anatPath.empty()) {
        run.warnings.push_back("no T1w in " + sessionDir.string() + ": using " +
                               fs::path(run.anatPath).filename().string() + " of " +
                               other.filename().string());
        break;
      }
  if (run.anatPath.empty())
    run.error = "no " + (space.empty() ? std::string("T1w") : "space-" + space + " T1w") +
                " image for sub-" + run.subject + " (looked in " + (sessionDir / "anat").string() +
                " and the subject's other anat folders)";
  const std::string rawStem = name.stem({"space", "desc", "res", "den", "cohort"});
  const fs::path relDir = fs::relative(bold.parent_path(), roots.dataset);
  std::vector<fs::path> events = {bold.parent_path() / (rawStem + "_events.tsv")};
  std::vector<fs::path> sidecars = {roots.dataset / ("task-" + run.task + "_bold.json")};
  if (roots.raw != roots.dataset) {
    events.push_back(roots.raw / relDir / (rawStem + "_events.tsv"));
    sidecars.push_back(roots.raw / ("task-" + run.task + "_bold.json"));
    sidecars.push_back(roots.raw / relDir / (rawStem + "_bold.json"));
  }
  events.push_back(roots.dataset / ("task-" + run.task + "_events.tsv"));
  if (roots.raw != roots.dataset)
    events.push_back(roots.raw / ("task-" + run.task + "_events.tsv"));
  sidecars.push_back(bold.parent_path() / (name.stem() + "_bold.json"));
  run.eventsPath = firstExisting(events);
  run.sidecarTrSeconds = sidecarTr(sidecars, run.sidecarPath, run.warnings);
  runs.push_back(std::move(run));
}

/// The raw dataset of a derivative one, when it sits where fMRIPrep's convention puts it.
fs::path rawRootOf(const fs::path& root) {
  std::ifstream in(root / "dataset_description.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.value("DatasetType", "") == "derivative") {
    const fs::path up = root.parent_path().parent_path();
    std::error_code ec;
    if (root.parent_path().filename() == "derivatives" &&
        fs::exists(up / "dataset_description.json", ec))
      return up;
  }
  return root;
}

std::string datasetName(const fs::path& root) {
  std::ifstream in(root / "dataset_description.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("Name") && j["Name"].is_string() &&
      !j["Name"].get<std::string>().empty())
    return j["Name"].get<std::string>();
  return fs::absolute(root).lexically_normal().filename().string();
}

}  // namespace

BidsDataset scanBidsDataset(const std::string& rootText, const RunSelection& selection) {
  std::error_code ec;
  fs::path root = rootText;
  while (root.has_relative_path() && root.filename().empty()) root = root.parent_path();
  if (!fs::is_directory(root, ec)) throw Error(rootText + ": not a folder (a BIDS dataset)");
  const std::vector<fs::path> subjectDirs = listed(root, "sub-", true);
  if (subjectDirs.empty()) throw Error(rootText + ": no sub-* folders: not a BIDS dataset");
  const Roots roots{root, rawRootOf(root)};
  std::set<std::string> wanted;
  for (const std::string& s : selection.subjects) wanted.insert(withoutPrefix(s, "sub-"));
  std::set<std::string> subjects, tasks, spaces, unmatched = wanted;
  BidsDataset dataset{rootText, datasetName(root), {}};
  for (const fs::path& subjectDir : subjectDirs) {
    const std::string subject = withoutPrefix(subjectDir.filename().string(), "sub-");
    subjects.insert(subject);
    if (!wanted.empty() && !wanted.count(subject)) continue;
    unmatched.erase(subject);
    std::vector<fs::path> sessionDirs = listed(subjectDir, "ses-", true);
    if (sessionDirs.empty()) sessionDirs = {subjectDir};
    for (const fs::path& sessionDir : sessionDirs)
      for (const fs::path& file : listed(sessionDir / "func", "sub-", false)) {
        const auto name = parseBidsName(file.filename().string());
        if (!name || name->suffix != "bold" || !isNifti(*name)) continue;
        tasks.insert(name->get("task"));
        if (name->has("space")) spaces.insert(name->get("space"));
        const bool spaceMatches =
            selection.space.empty()
                ? !name->has("space") && !name->has("desc")
                : name->get("space") == selection.space && name->get("desc") == "preproc";
        if (!spaceMatches || (!selection.task.empty() && name->get("task") != selection.task))
          continue;
        addRun(roots, subjectDir, sessionDir, file, *name, selection.space, dataset.runs);
      }
  }
  if (!unmatched.empty())
    throw Error("--filter: no subject " + joined(unmatched) + " in " + rootText + " (it has " +
                joined(subjects) + ")");
  if (dataset.runs.empty()) {
    std::string why = rootText + ": no BOLD run";
    if (!selection.task.empty()) why += " of task '" + selection.task + "'";
    why += selection.space.empty() ? " without a space entity (raw)"
                                   : " in space '" + selection.space + "' (desc-preproc)";
    why += "; tasks: " + joined(tasks) + "; spaces: " + joined(spaces);
    if (selection.space.empty() && !spaces.empty()) why += " (derivatives: give --space)";
    throw Error(why);
  }
  // A run stored twice (.nii and .nii.gz) is one run: the .nii.gz (sorted first) is kept.
  std::sort(dataset.runs.begin(), dataset.runs.end(), [](const BidsRun& a, const BidsRun& b) {
    return a.id != b.id ? a.id < b.id : a.boldPath > b.boldPath;
  });
  for (std::size_t i = 1; i < dataset.runs.size();)
    if (dataset.runs[i].id == dataset.runs[i - 1].id) {
      dataset.runs[i - 1].warnings.push_back(
          dataset.runs[i].boldPath + " is the same run: using " +
          fs::path(dataset.runs[i - 1].boldPath).filename().string());
      dataset.runs.erase(dataset.runs.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  return dataset;
}

std::string runToJson(const BidsRun& run) {
  nlohmann::json j{{"id", run.id},
                   {"subject", run.subject},
                   {"session", run.session},
                   {"task", run.task},
                   {"run", run.run},
                   {"bold", run.boldPath},
                   {"anat", run.anatPath},
                   {"events", run.eventsPath},
                   {"sidecar", run.sidecarPath},
                   {"warnings", run.warnings},
                   {"error", run.error}};
  if (run.sidecarTrSeconds) j["sidecar_tr_s"] = *run.sidecarTrSeconds;
  return j.dump();
}

BidsRun runFromJson(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  BidsRun run;
  run.id = j.at("id");
  run.subject = j.at("subject");
  run.session = j.at("session");
  run.task = j.at("task");
  run.run = j.at("run");
  run.boldPath = j.at("bold");
  run.anatPath = j.at("anat");
  run.eventsPath = j.at("events");
  run.sidecarPath = j.at("sidecar");
  run.warnings = j.at("warnings").get<std::vector<std::string>>();
  run.error = j.at("error");
  if (j.contains("sidecar_tr_s")) run.sidecarTrSeconds = j["sidecar_tr_s"].get<double>();
  return run;
}

}  // namespace boldray::batch
