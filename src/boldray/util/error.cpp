#include "boldray/util/error.h"

namespace boldray {

void throwFileError(std::string_view file, std::string_view field, std::string_view problem) {
  std::string message(file);
  message += ": ";
  if (!field.empty()) {
    message += field;
    message += ": ";
  }
  message += problem;
  throw Error(message);
}

}  // namespace boldray
