#pragma once
// Shared by the subcommands: robot loading, unit conversion for printing, JSON helpers.

#include <CLI/CLI.hpp>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dhik/dhik.hpp"

namespace dhik::cli {

/// Exit codes: 0 success (IK converged), 1 IK did not converge, 2 bad input.
inline constexpr int kExitOk = 0;
inline constexpr int kExitNotConverged = 1;
inline constexpr int kExitBadInput = 2;

/// The result of running a subcommand; set by its callback, read by main.
struct Outcome {
  int exit_code = kExitOk;
};

void add_robots(CLI::App& app, Outcome& out);
void add_show(CLI::App& app, Outcome& out);
void add_fk(CLI::App& app, Outcome& out);
void add_ik(CLI::App& app, Outcome& out);
void add_paper(CLI::App& app, Outcome& out);
void add_path(CLI::App& app, Outcome& out);
void add_plot(CLI::App& app, Outcome& out);
void add_view(CLI::App& app, Outcome& out);
void add_import_urdf(CLI::App& app, Outcome& out);

/// A number within [lo, hi] (open at lo where `above`: > lo), NaN and infinities refused: CLI11's
/// Range and PositiveNumber let NaN through, since every comparison with it is false.
CLI::Validator finite_number(double lo, double hi, bool above = false);
/// An integer in [0, 2^64 - 1] written in decimal digits: CLI11 alone wraps -1 to 2^64 - 1 and
/// clamps larger numbers to it (a mistyped --seed or --first-index changed the random streams);
/// passed on without leading zeros (octal to CLI11). A transform: `->transform(unsigned_integer())`.
CLI::Validator unsigned_integer();
/// An integer in [lo, hi] written in decimal digits (a sign allowed), passed on as plain digits
/// (CLI11 reads a leading 0 as octal): CLI11's Range said "Value 1.5 not in range 1 to 256" of
/// --threads 1.5, which is in range and not an integer. A transform: `->transform(integer_in(...))`.
CLI::Validator integer_in(long long lo, long long hi);
/// A target file (dhik ik --targets, dhik path --waypoints) opened for reading; dhik::Error naming
/// it for a directory or a file that cannot be opened.
std::ifstream open_target_file(const std::string& path);

/// Throws dhik::Error naming the option and its value, with `why`, when the option was given: an
/// option the request would not use is refused, not ignored.
void refuse_if_given(const CLI::Option* option, const std::string& why);

/// Throws the error at `where` (an option or a file's column, and its value) unless the robot has an
/// arm angle.
void require_arm_angle(const Robot& robot, ErrorContext where);
/// The joint (0-based) that --hold-joint (1-based; 0: not given), --hold-value and a hold_value
/// column hold: --hold-joint's, which must be one of the robot's, else a 7-DoF arm with a spherical
/// shoulder and wrist's default, joint 3. Throws the error at `where` on a robot with no default.
int held_joint(const Robot& robot, int hold_joint, ErrorContext where);

/// Joint values given on the command line (robot units) -> SI; checks the count.
Eigen::VectorXd joints_from_cli(const Robot& robot, const std::vector<double>& values, const std::string& option);

/// JSON of a vector.
nlohmann::ordered_json to_json(const Eigen::VectorXd& v);
/// {"length": "mm", "angle": "deg"}
nlohmann::ordered_json units_json(const Robot& robot);
/// Pose as the robot's units: position, abc, quaternion, matrix.
nlohmann::ordered_json pose_json(const Robot& robot, const Transform& pose);

/// io::write_file_atomically with SIGINT, SIGTERM and SIGHUP held back until the file is in place:
/// an interrupt mid-write then ends the program after the rename, leaving no temporary file behind.
void write_file_uninterrupted(const std::string& path, const std::string& content);
/// write_file_uninterrupted, or stdout when the path is empty or "-".
void write_file_or_stdout(const std::string& path, const std::string& content);

/// Formats numbers with a fixed precision, separated by spaces.
std::string join(const Eigen::VectorXd& v, int precision = 4);

}  // namespace dhik::cli

namespace dhik::cli {

/// Solver settings the commands share.
struct SolverChoice {
  std::string name = "auto";
  int threads = 1;
  std::string attenuation = "exponential";
  int candidates = 16;
  double sigma = ParallelOptions{}.sigma;
  double paper_tolerance = 0.0;  ///< eps_r on the pose vector (robot units); 0: true errors
  /// auto: AutoOptions' held joint (-1: the class's default) and value, or a 7-DoF arm's arm angle (SI).
  int locked_joint = -1;
  double locked_value = std::numeric_limits<double>::quiet_NaN();
  double arm_angle = std::numeric_limits<double>::quiet_NaN();
  /// A paper solver's option given on the command line: make_solver refuses it where the chosen
  /// solver does not use it, rather than ignore it.
  struct Given {
    std::string option, value;
    bool parallel_only;  ///< --solver parallel's alone, else both paper solvers'
  };
  std::vector<Given> given;
};
void add_solver_options(CLI::App& cmd, SolverChoice& choice);
std::unique_ptr<Solver> make_solver(const SolverChoice& choice);

}  // namespace dhik::cli

namespace dhik::cli {

/// ROBOT on the command line: a built-in robot's name, a robot file, or a URDF file (a path ending in
/// .urdf) with the links its chain runs between and the units to show it in.
struct RobotArg {
  std::string robot;
  std::string base, tip;  ///< URDF: the chain's links (empty: the root, the one tip)
  std::string units;      ///< URDF: m-rad (the default) or mm-deg
};
/// Registers the ROBOT positional and --base, --tip, --units.
void add_robot_options(CLI::App& cmd, RobotArg& arg);
/// Registers --base, --tip and --units alone (import-urdf has its own positional).
void add_urdf_options(CLI::App& cmd, RobotArg& arg);
/// The URDF options the arguments ask for (snapping at its defaults).
io::UrdfOptions urdf_options(const RobotArg& arg);
/// The robot the arguments name (io::load_robot with the URDF options): --base, --tip and --units
/// given for a robot that is not URDF are an error.
Robot load_robot(const RobotArg& arg);

}  // namespace dhik::cli
