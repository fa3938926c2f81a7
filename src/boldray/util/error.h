#pragma once
// The one exception type of the library: its message is a line a user can act on.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace boldray {

/// An error worth showing to the user as it is (no stack trace, no error codes).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// "FILE: FIELD: problem" — the shape of every file error.
[[noreturn]] void throwFileError(std::string_view file, std::string_view field,
                                 std::string_view problem);

/// Warnings gathered while loading or preparing data; the app decides where they are shown.
using Warnings = std::vector<std::string>;

}  // namespace boldray
