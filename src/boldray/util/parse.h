#pragma once
// Numbers in text that users and files write (script arguments, TSV cells).

#include <optional>
#include <string>

namespace boldray {

/// The number `text` spells, whole (nothing after it, finite), or nothing.
std::optional<double> parseNumber(const std::string& text);

}  // namespace boldray
