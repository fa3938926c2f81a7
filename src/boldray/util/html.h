#pragma once
// Text placed in HTML (the batch report, an exported page): the one escaping rule.

#include <string>
#include <string_view>

namespace boldray {

/// `text` with &, <, >, " and ' escaped, for element text and quoted attribute values.
std::string htmlEscaped(std::string_view text);

}  // namespace boldray
