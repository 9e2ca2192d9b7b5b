#pragma once
/// Target files (CSV) in and results (CSV, JSON) out, in the robot's units.
///
/// Input: a header row, then one target per row. Columns `x, y, z`, then either `A, B, C` (Z-Y-X
/// Euler) or `qw, qx, qy, qz`, optionally a seed `q1 ... qn`, and optionally last a 7-DoF arm's
/// redundancy for that target, `arm_angle` or `hold_value` (`dhik ik` with auto, `--all` or `--nearest`). A
/// quaternion whose norm is within 1e-3 of 1 is normalised; any other is rejected (it is more
/// likely a typing error than a rotation).

#include <cstdint>
#include <istream>
#include <limits>
#include <string>
#include <vector>

#include "dhik/analytic.hpp"
#include "dhik/ik.hpp"

namespace dhik::io {

/// A target file's optional last column: the redundancy a 7-DoF arm holds for that row.
enum class RowRedundancy { none, arm_angle, hold_value };

struct TargetRow {
  std::int64_t line = 0;  ///< 1-based line in the file
  IkRequest request;      ///< target and seed filled in (SI); the rest left at defaults
  /// The `arm_angle` or `hold_value` column's value, in the robot's units (the held joint's unit is
  /// the caller's to know); NaN without the column.
  double redundancy = std::numeric_limits<double>::quiet_NaN();
  std::string error;  ///< non-empty when the row could not be read (with keep_going)
};

/// Reads a target CSV a chunk at a time, so that files of any size stream in constant memory.
/// Without keep_going the first bad row throws dhik::Error (file, line, column, value); with it,
/// bad rows come back with `error` set, in their place, and the others are read.
class TargetReader {
 public:
  /// `in` must outlive the reader; `file` names it in errors ("-" for standard input).
  TargetReader(std::istream& in, std::string file, const Robot& robot, bool keep_going = false);
  /// Reads up to `max_rows` rows into `rows` (cleared first). Returns false once the input is
  /// exhausted and no row was read. Throws when the input has no header.
  bool read(std::size_t max_rows, std::vector<TargetRow>& rows);
  /// Data rows read so far (bad ones included): the next row's index in the file.
  [[nodiscard]] std::size_t rows_read() const noexcept { return rows_read_; }

  /// The meaning of the columns, from the header.
  struct Layout {
    bool quaternion = false;
    bool start = false;
    RowRedundancy redundancy = RowRedundancy::none;
    std::size_t columns = 0;
  };
  /// The header's layout, once the first read has seen it.
  [[nodiscard]] const Layout& layout() const noexcept { return layout_; }
  /// The header's line (1-based; after comment and blank lines), once the first read has seen it.
  [[nodiscard]] std::int64_t header_line() const noexcept { return header_line_; }
  /// The file's name in errors, as given.
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

 private:
  std::istream& in_;
  std::string file_;
  const Robot& robot_;
  bool keep_going_;
  std::vector<std::string> header_;
  Layout layout_;
  std::int64_t line_ = 0, header_line_ = 0;
  std::size_t rows_read_ = 0;
};

/// Reads a whole target CSV from text or a file (small files; TargetReader streams).
std::vector<TargetRow> parse_targets_csv(const std::string& text, const std::string& file, const Robot& robot,
                                         bool keep_going = false);
std::vector<TargetRow> load_targets_csv(const std::string& path, const Robot& robot, bool keep_going = false);

enum class ResultFormat {
  csv,    ///< a header, then `line, status, iterations, position_error, orientation_error, time_us, q1..qn`
  json,   ///< {"robot", "units", "results": [ {...}, ... ]}, streamed
  jsonl,  ///< one result object per line (JSON Lines)
};
const char* to_string(ResultFormat format) noexcept;

/// What a row of a ResultWriter holds.
enum class ResultRows {
  per_target,  ///< one IkResult per target (append(row, IkResult))
  /// Every solution (append(row, IkSolutions)). CSV: one row per solution, `line, solution, count,
  /// time_us` (the whole target's solve), then `status, complete, within_limits, position_error,
  /// orientation_error, distance, shoulder, elbow, wrist, q1..qn`; a target with no solution gets one
  /// row with solution 0 and empty numbers. JSON: one object per target with `solutions: [...]`.
  per_solution,
};

/// The fields of a solution set as JSON object members (no braces): `"status", "method",
/// "kinematic_class", "complete", "truncated", "count", "distinct", "time_us", "solutions": [{"q",
/// "within_limits", "position_error", "orientation_error", "distance", "singular", "free_joints"
/// (1-based), "branch": {"shoulder", "elbow", "wrist"} (names, null where the class has none),
/// "family"}]`, in the robot's units (distance: |q - start| in SI units, as IkSolution).
void append_solutions_json(std::string& out, const Robot& robot, const IkSolutions& solutions);

/// Writes results a row at a time, in the robot's units, to a string the caller drains (append(),
/// then take()), so that output streams in constant memory. A row that could not be read has
/// status `invalid_input` and empty numbers (CSV) or its error (JSON).
class ResultWriter {
 public:
  ResultWriter(const Robot& robot, ResultFormat format, ResultRows rows = ResultRows::per_target);
  void append(const TargetRow& row, const IkResult& result);
  /// A per_solution writer's row(s) for one target.
  void append(const TargetRow& row, const IkSolutions& solutions);
  /// Closes the document (JSON's array); call once, after the last row.
  void finish();
  /// What has been written since the last take().
  [[nodiscard]] std::string take();
  [[nodiscard]] std::string& buffer() noexcept { return out_; }

 private:
  /// A JSON row's start, `{"line": N, `; for a row that could not be read also its status and
  /// error, returning false.
  bool json_row_begin(const TargetRow& row);
  void json_row_end();
  const Robot& robot_;
  ResultFormat format_;
  ResultRows rows_;
  std::string out_;
  bool first_ = true;
};

std::string results_csv(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results);
std::string results_json(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results);

/// q in the robot's units (deg or mm where the robot says so).
Eigen::VectorXd to_robot_units(const Robot& robot, const Eigen::VectorXd& q_si);
Eigen::VectorXd from_robot_units(const Robot& robot, const Eigen::VectorXd& q);

}  // namespace dhik::io
