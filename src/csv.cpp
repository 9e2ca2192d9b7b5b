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

namespace {
/// The quoted cell that starts at line[open] ('"'), unquoted, into `cell`; returns the index just
/// past its closing quote, or npos when the line ends first.
std::size_t unquote(std::string_view line, std::size_t open, std::string& cell) {
  cell.clear();
  for (std::size_t i = open + 1; i < line.size(); ++i) {
    if (line[i] != '"') {
      cell += line[i];
    } else if (i + 1 < line.size() && line[i + 1] == '"') {
      cell += '"';
      ++i;
    } else {
      return i + 1;
    }
  }
  return std::string_view::npos;
}
}  // namespace

std::vector<std::string> split_csv_line(std::string_view line, const std::string& file, std::int64_t line_number) {
  std::vector<std::string> out;
  const bool quotes = line.find('"') != std::string_view::npos;  // none (the common case): one find a cell
  std::size_t start = 0;
  while (true) {
    const std::size_t text = quotes ? line.find_first_not_of(" \t", start) : std::string_view::npos;
    if (text != std::string_view::npos && line[text] == '"') {
      std::string cell;
      const std::size_t end = unquote(line, text, cell);
      const std::size_t next = end == std::string_view::npos ? end : line.find_first_not_of(" \t\r", end);
      if (end == std::string_view::npos || (next != std::string_view::npos && line[next] != ','))
        throw Error(ErrorContext{file, line_number, {}, "cell", std::string(line.substr(text))},
                    end == std::string_view::npos
                        ? "a quoted cell must end on its line (its closing quote is missing)"
                        : "a quoted cell's closing quote must be followed by a comma or the line's end");
      out.push_back(std::move(cell));
      if (next == std::string_view::npos) return out;
      start = next + 1;
      continue;
    }
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

double finite_cell(const std::string& cell, const std::string& column, const std::string& file, std::int64_t line) {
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
