#include "boldray/model/events.h"

#include "boldray/util/parse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace boldray::model {
namespace {

/// A number of the file, or nullopt for BIDS's `n/a`; throws naming where it is.
std::optional<double> numberCell(const std::string& text, const std::string& where,
                                 const char* column) {
  if (text == "n/a") return std::nullopt;
  const std::optional<double> value = parseNumber(text);
  if (!value) throw Error(where + ": " + column + " '" + text + "' is not a number");
  return value;
}

}  // namespace

std::vector<Event> readEventsTsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the events file");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty (expected a header line)");
  const std::vector<std::string> columns = tsvCells(line);
  const auto find = [&](const char* name) -> std::optional<std::size_t> {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end()) return std::nullopt;
    return static_cast<std::size_t>(it - columns.begin());
  };
  const auto onset = find("onset"), duration = find("duration");
  if (!onset || !duration)
    throw Error(path + ": no '" + std::string(onset ? "duration" : "onset") +
                "' column (a BIDS events.tsv has onset and duration)");
  const auto trialType = find("trial_type"), modulation = find("modulation");
  std::vector<Event> events;
  for (int lineNo = 2; std::getline(in, line); ++lineNo) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = tsvCells(line);
    const std::string where = path + ":" + std::to_string(lineNo);
    if (cells.size() != columns.size())
      throw Error(where + ": " + std::to_string(cells.size()) + " columns, the header has " +
                  std::to_string(columns.size()));
    Event e;
    e.line = lineNo;
    const auto start = numberCell(cells[*onset], where, "onset");
    if (!start) throw Error(where + ": onset is n/a (every event needs one)");
    e.onsetSeconds = *start;
    e.durationSeconds = numberCell(cells[*duration], where, "duration").value_or(0);
    if (e.durationSeconds < 0) throw Error(where + ": duration must not be negative");
    if (modulation) e.amplitude = numberCell(cells[*modulation], where, "modulation").value_or(1);
    e.trialType = trialType && cells[*trialType] != "n/a" && !cells[*trialType].empty()
                      ? cells[*trialType]
                      : kDefaultTrialType;
    events.push_back(std::move(e));
  }
  if (events.empty()) throw Error(path + ": no events (only a header)");
  return events;
}

std::vector<Event> blockEvents(double restSeconds, double taskSeconds, double offsetSeconds,
                               double runSeconds) {
  if (!(restSeconds > 0) || !(taskSeconds > 0))
    throw Error("--blocks: rest and task must be longer than 0 s");
  std::vector<Event> events;
  for (double onset = offsetSeconds + restSeconds; onset < runSeconds;
       onset += restSeconds + taskSeconds)
    events.push_back({onset, taskSeconds, 1, kDefaultTrialType, 0});
  return events;
}

std::vector<std::string> trialTypes(const std::vector<Event>& events) {
  std::set<std::string> types;
  for (const Event& e : events) types.insert(e.trialType);
  return {types.begin(), types.end()};
}

void warnEventsPastTheEnd(const std::vector<Event>& events, double runSeconds,
                          const std::string& source, Warnings& warnings) {
  std::string lines;
  int count = 0;
  for (const Event& e : events)
    if (e.onsetSeconds >= runSeconds) {
      ++count;
      if (count <= 10) lines += (lines.empty() ? "" : ", ") + std::to_string(e.line);
    }
  if (count == 0) return;
  char text[160];
  std::snprintf(text, sizeof text, "%d event%s start%s after the run's end (%.1f s)", count,
                count > 1 ? "s" : "", count > 1 ? "" : "s", runSeconds);
  warnings.push_back(source + ": " + text + " and are left out of the model (line" +
                     (count > 1 ? "s " : " ") + lines + (count > 10 ? ", ..." : "") + ")");
}

}  // namespace boldray::model
