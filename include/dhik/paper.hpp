#pragma once
/// The seed paper's printed test cases (Tables II to IV), as data the experiments and tests use.

#include <optional>
#include <string>
#include <vector>

#include "dhik/ik.hpp"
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

/// The built-in robot that runs a row of the cases: Table IV's 7-DoF robot has no printed D-H table,
/// so iiwa7 stands in for it.
std::string builtin_robot_for(const std::string& paper_robot);

// ---------------------------------------------------------------------------------------------
// The paper's experiments (section IV), run as `dhik paper` runs them. Results are in SI (m, rad);
// the caller converts for printing.

struct ExperimentOptions {
  std::uint64_t seed = 1;      ///< random targets and the parallel method's noise
  int threads = 0;             ///< the parallel method's threads, the caller's included; 0: all cores
  double eps_r = 1.0;          ///< the paper's stop threshold on |X - X_final| (mm and deg)
  bool record_traces = false;  ///< keep each printed case's traces (IkResult::trace), for the figures
  bool averages = true;        ///< also run the averages over random reachable targets
};

/// One printed case solved by both methods from the printed start (or home, q = 0).
struct CaseRun {
  Case paper_case;
  std::string robot;  ///< the built-in that ran it
  Transform target;   ///< the printed target, SI
  IkRequest request;  ///< as solved (iteration budget, no time budget)
  IkResult parallel, single;
  std::optional<PoseError> paper_q_reaches;  ///< FK of the printed solution against the target
  /// SCARA rows: the printed (A, 0, 0) is unreachable with alpha2 = 180; the (A, 0, 180) reading.
  struct Flipped {
    Vector6 target;  ///< pose vector, paper units
    IkResult parallel, single;
  };
  std::optional<Flipped> c180;
};

/// Averages over random reachable targets in the paper's trial counts, for one robot and tolerance.
struct AverageRun {
  std::string robot, paper_robot;
  bool tight = false;  ///< 1e-6 m and rad; otherwise the paper's eps_r
  int trials = 0, converged_parallel = 0, converged_single = 0, converged_lm = 0;
  double mean_iterations_parallel = 0, mean_iterations_single = 0;
  double mean_position_error = 0, mean_orientation_error = 0;  ///< parallel, over its converged trials; m, rad
  double mean_time_parallel_us = 0, mean_time_single_us = 0, median_time_lm_us = 0;
  Headline paper;
};

struct ExperimentReport {
  ExperimentOptions options;
  int threads = 0;  ///< as run
  int candidates = 0;
  double sigma = 0;
  std::vector<CaseRun> cases;
  std::vector<AverageRun> averages;
};

/// Runs every printed case, then (options.averages) the random-target averages. Iteration budgets
/// only, so that the outcome does not depend on the machine's load.
ExperimentReport run_experiments(const ExperimentOptions& options = {});

}  // namespace dhik::paper
