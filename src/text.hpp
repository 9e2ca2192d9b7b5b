#pragma once
// Text written into SVG and HTML: escaped, and always valid UTF-8; UTF-8 checks for names.

#include <string>
#include <string_view>

namespace dhik::detail {

/// `text` escaped for XML character data and attribute values (& < > " '), with invalid UTF-8 and
/// control characters (which XML 1.0 forbids) replaced by U+FFFD.
std::string xml_text(std::string_view text);

/// True when `text` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool valid_utf8(std::string_view text) noexcept;

/// `text` for an error message: invalid UTF-8 bytes and control characters as \xNN escapes.
std::string printable(std::string_view text);

}  // namespace dhik::detail
