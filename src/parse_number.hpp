#pragma once
// One way to read a number from text, shared by every reader (robot files, target CSV, paper cases).

#include <charconv>
#include <string_view>
#include <system_error>

namespace dhik::detail {

/// Reads all of `s` as a double (an optional leading '+' allowed). Returns std::errc{} on success,
/// std::errc::result_out_of_range when it overflows, std::errc::invalid_argument otherwise (empty
/// text or trailing characters included). Finiteness is the caller's check.
inline std::errc parse_double(std::string_view s, double& value) {
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return std::errc::invalid_argument;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc()) return ec;
  return ptr == last ? std::errc() : std::errc::invalid_argument;
}

}  // namespace dhik::detail
