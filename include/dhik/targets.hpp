#pragma once
/// Target files (CSV) in and results (CSV, JSON) out, in the robot's units.
///
/// Input: a header row, then one target per row. Columns `x, y, z`, then either `A, B, C` (Z-Y-X
/// Euler) or `qw, qx, qy, qz`, and optionally a seed `q1 ... qn`. A quaternion whose norm is within
/// 1e-3 of 1 is normalised; any other is rejected (it is more likely a typing error than a rotation).

#include <string>
#include <vector>

#include "dhik/ik.hpp"

namespace dhik::io {

struct TargetRow {
  int line = 0;       ///< 1-based line in the file
  IkRequest request;  ///< target and seed filled in (SI); the rest left at defaults
  std::string error;  ///< non-empty when the row could not be read (with keep_going)
};

/// Reads a target CSV. Without keep_going the first bad row throws dhik::Error (file, line, column,
/// value); with it, bad rows come back with `error` set and the others are read.
std::vector<TargetRow> parse_targets_csv(const std::string& text, const std::string& file, const Robot& robot,
                                         bool keep_going = false);
std::vector<TargetRow> load_targets_csv(const std::string& path, const Robot& robot, bool keep_going = false);

/// `status, iterations, position_error, orientation_error, time_us, q1 ... qn` per row, in the
/// robot's units; a row that could not be read has status `invalid_input` and empty numbers.
std::string results_csv(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results);
std::string results_json(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results);

/// q in the robot's units (deg or mm where the robot says so).
Eigen::VectorXd to_robot_units(const Robot& robot, const Eigen::VectorXd& q_si);
Eigen::VectorXd from_robot_units(const Robot& robot, const Eigen::VectorXd& q);

}  // namespace dhik::io
