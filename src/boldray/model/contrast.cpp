#include "boldray/model/contrast.h"

#include <cctype>
#include <cstdlib>

#include "boldray/util/error.h"

namespace boldray::model {
namespace {

bool nameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

}  // namespace

std::vector<double> contrastWeights(const std::string& expression, const DesignMatrix& design) {
  std::vector<double> weights(design.columnCount(), 0.0);
  const auto fail = [&](const std::string& why) {
    throw Error("--contrast '" + expression + "': " + why);
  };
  std::size_t i = 0;
  const auto skipSpaces = [&] {
    while (i < expression.size() && expression[i] == ' ') ++i;
  };
  bool any = false;
  while (true) {
    skipSpaces();
    if (i >= expression.size()) break;
    double sign = 1;
    if (expression[i] == '+' || expression[i] == '-') {
      sign = expression[i] == '-' ? -1 : 1;
      ++i;
      skipSpaces();
    } else if (any) {
      fail("expected + or - before '" + expression.substr(i) + "'");
    }
    double factor = 1;
    // A number, then '*': its weight.
    const char* start = expression.c_str() + i;
    char* end = nullptr;
    const double number = std::strtod(start, &end);
    if (end != start && (std::isdigit(static_cast<unsigned char>(*start)) || *start == '.')) {
      std::size_t after = i + std::size_t(end - start);
      while (after < expression.size() && expression[after] == ' ') ++after;
      if (after < expression.size() && expression[after] == '*') {
        factor = number;
        i = after + 1;
        skipSpaces();
      }
    }
    const std::size_t nameStart = i;
    while (i < expression.size() && nameChar(expression[i])) ++i;
    if (i == nameStart)
      fail("expected a regressor's name at '" + expression.substr(nameStart) + "'");
    const std::string name = expression.substr(nameStart, i - nameStart);
    std::size_t column = 0;
    try {
      column = design.columnIndex(name);
    } catch (const Error& e) {
      fail(e.what());
    }
    weights[column] += sign * factor;
    any = true;
  }
  if (!any) fail("no regressor named");
  return weights;
}

std::vector<std::vector<double>> contrastRows(const std::string& expression,
                                              const DesignMatrix& design) {
  std::vector<std::vector<double>> rows;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = expression.find(';', start);
    const std::string row = expression.substr(start, end - start);
    if (row.find_first_not_of(' ') == std::string::npos)
      throw Error("--contrast '" + expression + "': an empty row (rows are joined by ;)");
    rows.push_back(contrastWeights(row, design));
    if (end == std::string::npos) return rows;
    start = end + 1;
  }
}

std::string contrastLabel(const std::string& expression) {
  std::string label;
  bool upper = false;
  for (char c : expression) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      label += upper ? char(std::toupper(static_cast<unsigned char>(c))) : c;
      upper = false;
    } else if (c == '-') {
      label += "Minus";
      upper = true;
    } else if (c == '+') {
      label += "Plus";
      upper = true;
    } else if (c == '*') {
      label += "Times";
      upper = true;
    } else if (c == ';') {
      label += "And";
      upper = true;
    } else if (c == '.') {
      label += "p";
    } else if (c == '_') {
      upper = true;
    }
  }
  return label.empty() ? "contrast" : label;
}

}  // namespace boldray::model
