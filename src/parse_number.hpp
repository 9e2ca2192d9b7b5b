#pragma once
// One way to read a number from text, shared by every reader (robot files, target CSV, paper cases).

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace dhik::detail {

/// Reads all of `s` as a double (an optional leading '+' allowed, but not "+-1" or "++1"). Returns
/// std::errc{} on success (a number too small for a double reads as its nearest, 0 or a subnormal),
/// std::errc::result_out_of_range when it overflows, std::errc::invalid_argument otherwise (empty
/// text or trailing characters included). Finiteness is the caller's check.
inline std::errc parse_double(std::string_view s, double& value) {
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') {
    ++first;
    if (first != last && (*first == '-' || *first == '+')) return std::errc::invalid_argument;
  }
  if (first == last) return std::errc::invalid_argument;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range && ptr == last) {
    // from_chars says so for underflow too: strtod tells them apart (its overflow is +-HUGE_VAL).
    // (strtod follows LC_NUMERIC: it must read all of the text, or the answer stands.)
    const std::string text(first, last);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() + text.size() && std::isfinite(v)) {
      value = v;
      return std::errc();
    }
    return ec;
  }
  if (ptr != last) return std::errc::invalid_argument;  // trailing characters, whatever came before
  return ec;
}

}  // namespace dhik::detail
