#include "boldray/model/confounds.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "boldray/util/parse.h"

namespace boldray::model {

std::vector<std::string> confoundColumnNames(const std::vector<std::string>& requested) {
  static const std::vector<std::string> motion6 = {"trans_x", "trans_y", "trans_z",
                                                   "rot_x",   "rot_y",   "rot_z"};
  std::vector<std::string> names;
  for (const std::string& r : requested) {
    if (r == "motion6" || r == "motion24") {
      for (const std::string& m : motion6) names.push_back(m);
      if (r == "motion24")
        for (const char* suffix : {"_derivative1", "_power2", "_derivative1_power2"})
          for (const std::string& m : motion6) names.push_back(m + suffix);
    } else {
      names.push_back(r);
    }
  }
  return names;
}

Confounds readConfounds(const std::string& path, const std::vector<std::string>& requested,
                        std::int64_t timePoints) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the confounds file");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty (expected a header of column names)");
  const std::vector<std::string> header = tsvCells(line);
  Confounds c;
  c.names = confoundColumnNames(requested);
  std::vector<std::size_t> index;
  std::string missing;
  for (const std::string& name : c.names) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      missing += (missing.empty() ? "" : ", ") + name;
    else
      index.push_back(std::size_t(it - header.begin()));
  }
  if (!missing.empty())
    throw Error(path + ": no column " + missing + " (the file has " +
                std::to_string(header.size()) + " columns: " + header.front() + ", ...)");
  std::vector<std::vector<std::optional<double>>> values(c.names.size());
  std::int64_t rows = 0;
  for (int lineNo = 2; std::getline(in, line); ++lineNo) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = tsvCells(line);
    if (cells.size() != header.size())
      throw Error(path + ":" + std::to_string(lineNo) + ": " + std::to_string(cells.size()) +
                  " columns, the header has " + std::to_string(header.size()));
    for (std::size_t k = 0; k < index.size(); ++k) {
      const std::string& cell = cells[index[k]];
      std::optional<double> v;
      if (cell != "n/a") {
        v = parseNumber(cell);
        if (!v)
          throw Error(path + ":" + std::to_string(lineNo) + ": " + c.names[k] + " '" + cell +
                      "' is not a number");
      }
      values[k].push_back(v);
    }
    ++rows;
  }
  if (rows != timePoints)
    throw Error(path + ": " + std::to_string(rows) + " rows, the run has " +
                std::to_string(timePoints) + " time points");
  for (std::size_t k = 0; k < values.size(); ++k) {
    double sum = 0;
    int known = 0;
    for (const auto& v : values[k])
      if (v) sum += *v, ++known;
    if (known == 0) throw Error(path + ": column " + c.names[k] + " is n/a in every row");
    const double mean = sum / known;
    std::vector<double> column;
    for (const auto& v : values[k]) column.push_back(v.value_or(mean));
    c.columns.push_back(std::move(column));
  }
  return c;
}

}  // namespace boldray::model
