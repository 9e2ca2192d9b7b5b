#include "dhik/error.hpp"

#include <fmt/format.h>

#include "text.hpp"

namespace dhik {
namespace {
/// Messages echo input bytes (yaml-cpp quotes offending characters raw); a NUL would cut the C
/// string what() short, so it is written as \0.
std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\0')
      out += "\\0";
    else
      out += c;
  }
  return out;
}

/// A field or value quoted from the input: printable (control bytes and invalid UTF-8 as \xNN), and
/// at most 200 bytes of it (a 1 MB cell made a 1 MB message).
std::string quoted(const std::string& text) {
  constexpr std::size_t kMax = 200;
  if (text.size() <= kMax) return detail::printable(text);
  std::size_t cut = kMax;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // a whole UTF-8 character
  return fmt::format("{}... ({} bytes)", detail::printable(std::string_view(text).substr(0, cut)), text.size());
}

std::string describe(const ErrorContext& c, const std::string& message) {
  std::string out;
  if (!c.file.empty()) {
    out += c.file;
    if (c.line) out += fmt::format(":{}", *c.line);
    out += ": ";
  }
  if (c.joint) out += fmt::format("joint {}: ", *c.joint);
  if (!c.field.empty()) out += fmt::format("field '{}': ", quoted(c.field));
  out += message;
  if (!c.value.empty()) out += fmt::format(" (value: {})", quoted(c.value));
  return printable(out);
}
}  // namespace

Error::Error(ErrorContext context, const std::string& message)
    : std::runtime_error(describe(context, message)), context_(std::move(context)), message_(printable(message)) {}

Error Error::with_location(const std::string& file, std::optional<std::int64_t> line) const {
  ErrorContext c = context_;
  c.file = file;
  if (!c.line) c.line = line;
  return Error(std::move(c), message_);
}

}  // namespace dhik

namespace dhik::detail {

void throw_size_error(const char* function, const char* argument, std::size_t expected, std::size_t given) {
  throw Error(ErrorContext{{}, {}, {}, argument, fmt::format("{} entries", given)},
              fmt::format("{}: expected {} entries (one per joint), got {}", function, expected, given));
}

void throw_workspace_error(const char* function, std::size_t workspace_dof, std::size_t robot_dof) {
  throw Error(ErrorContext{{}, {}, {}, "workspace", fmt::format("made for a {}-joint robot", workspace_dof)},
              fmt::format("{}: the workspace was made for another robot than the one given ({} joints); make one "
                          "per robot",
                          function, robot_dof));
}

}  // namespace dhik::detail
