#pragma once
// Text written into SVG and HTML: escaped, and always valid UTF-8.

#include <string>
#include <string_view>

namespace dhik::detail {

/// `text` escaped for XML character data and attribute values (& < > " '), with invalid UTF-8 and
/// control characters (which XML 1.0 forbids) replaced by U+FFFD.
std::string xml_text(std::string_view text);

}  // namespace dhik::detail
