#include "csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dhik/error.hpp"
#include "parse_number.hpp"

namespace dhik::detail {

std::ifstream open_input(const std::string& path, std::string_view what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(ErrorContext{path, {}, {}, {}, {}}, fmt::format("is a directory, not a {}", what));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorContext{path, {}, {}, {}, {}}, fmt::format("cannot open the {}", what));
  return in;
}

std::string read_text_file(const std::string& path, std::string_view what) {
  std::ifstream in = open_input(path, what);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(ErrorContext{path, {}, {}, {}, {}}, fmt::format("cannot read the {}", what));
  return ss.str();
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

double finite_cell(const std::string& cell, const std::string& column, const std::string& file,
                   std::int64_t line) {
  double v = 0;
  const std::errc ec = parse_double(cell, v);
  if (ec == std::errc::result_out_of_range)
    throw Error(ErrorContext{file, line, {}, column, cell}, "is out of the range of a double (must be finite)");
  if (ec != std::errc())
    throw Error(ErrorContext{file, line, {}, column, cell.empty() ? "(empty)" : cell}, "not a number");
  if (!std::isfinite(v)) throw Error(ErrorContext{file, line, {}, column, cell}, "must be finite");
  return v;
}

}  // namespace dhik::detail
