#pragma once
/// The seed paper's printed test cases (Tables II to IV), as data the experiments and tests use.

#include <optional>
#include <string>
#include <vector>

#include "dhik/robot.hpp"

namespace dhik::paper {

/// One printed row, in the paper's units (mm, deg).
struct Case {
  std::string robot;                     ///< puma260, kuka, puma560, scara, or redundant7 (Table IV, no D-H table)
  std::string table;                     ///< II-a ... IV
  Vector6 target;                        ///< x, y, z, A, B, C
  std::optional<Eigen::VectorXd> start;  ///< absent: "home", which the paper never prints
  Eigen::VectorXd paper_q;
  int paper_iterations_parallel = 0;
  int paper_iterations_single = 0;
  double paper_position_error_mm = 0;
  double paper_orientation_error_deg = 0;
  double paper_time_ms = 0;
  std::optional<Eigen::VectorXd> singular_q;  ///< Table III-b: the singular q the target came from
};

/// Parses cases.tsv (tab-separated, '#' comments, one header row). Throws dhik::Error naming the line.
std::vector<Case> parse_cases(const std::string& text, const std::string& file = "cases.tsv");
/// The copy built into the library (tests/data/paper_cases.tsv at build time).
const std::string& builtin_cases_tsv();

/// The paper's averages (NOTES: "headline figures"), for the comparison tables.
struct Headline {
  std::string robot;
  int trials;
  double iterations_parallel, iterations_single, position_error_mm, orientation_error_deg, time_ms;
};
const std::vector<Headline>& headlines();

}  // namespace dhik::paper
