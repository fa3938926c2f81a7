#pragma once
// Numbers in text that users and files write (script arguments, TSV cells).

#include <optional>
#include <string>
#include <vector>

namespace boldray {

/// The number `text` spells, whole (nothing after it, finite), or nothing.
std::optional<double> parseNumber(const std::string& text);

/// A number as the shortest text that parses back to it (strtold, then to double, as CLI11 and
/// parseNumber read it); a whole number as one (120, not 1.2e+02). Not std::to_chars: the web
/// build's libc++ (Emscripten 3.1.6) has no floating-point to_chars.
std::string numberText(double value);

/// The cells of one line of a TSV, each without surrounding spaces or a CR (a trailing tab
/// makes a last, empty cell).
std::vector<std::string> tsvCells(const std::string& line);

}  // namespace boldray
