#pragma once
// Numbers in text that users and files write (script arguments, TSV cells).

#include <optional>
#include <string>
#include <vector>

namespace boldray {

/// The number `text` spells, whole (nothing after it, finite), or nothing.
std::optional<double> parseNumber(const std::string& text);

/// The cells of one line of a TSV, each without surrounding spaces or a CR (a trailing tab
/// makes a last, empty cell).
std::vector<std::string> tsvCells(const std::string& line);

}  // namespace boldray
