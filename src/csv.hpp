#pragma once
// Small pieces every reader of files shares: opening and reading a whole file, trimming, splitting a line at commas,
// and reading one cell as a finite number with the file, line, column and value in the error.

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace dhik::detail {

/// The file opened for reading (binary); throws dhik::Error naming the path: "is a directory, not a
/// <what>" or "cannot open the <what>".
std::ifstream open_input(const std::string& path, std::string_view what);

/// The whole file as text (open_input); throws dhik::Error naming the path.
std::string read_text_file(const std::string& path, std::string_view what);

/// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(std::string_view s);

/// The comma-separated cells of one line, each trimmed. A cell may be quoted, as spreadsheets and
/// pandas write one that holds a comma: "elbow up, flip" is one cell, "" inside it one quote mark.
/// A quoted cell must end on its line and be followed by its comma or the line's end: otherwise
/// throws dhik::Error naming the file, the line and the cell.
std::vector<std::string> split_csv_line(std::string_view line, const std::string& file, std::int64_t line_number);

/// One cell as a finite number; throws dhik::Error naming the file, the line, the column and the value.
double finite_cell(const std::string& cell, const std::string& column, const std::string& file, std::int64_t line);

/// The 1-based lines of a text: calls on_line(line_number, trimmed_text) for every line that is not
/// empty and does not start with '#'. A UTF-8 byte order mark before the first line is skipped
/// (spreadsheets' "CSV UTF-8" writes one).
template <class OnLine>
void for_each_csv_line(const std::string& text, OnLine&& on_line) {
  std::size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  int number = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    const std::string line = trim(std::string_view(text).substr(start, end - start));
    if (!line.empty() && line[0] != '#') on_line(number, line);
    start = end + 1;
  }
}

}  // namespace dhik::detail
