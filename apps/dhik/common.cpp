#include "common.hpp"

#include <fmt/format.h>
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <string_view>
#include <utility>

namespace dhik::cli {

void write_file_uninterrupted(const std::string& path, const std::string& content) {
  sigset_t held, previous;
  sigemptyset(&held);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&held, sig);
  pthread_sigmask(SIG_BLOCK, &held, &previous);
  struct Restore {  // also when the write throws
    sigset_t* mask;
    ~Restore() { pthread_sigmask(SIG_SETMASK, mask, nullptr); }
  } restore{&previous};
  io::write_file_atomically(path, content);
}

void write_file_or_stdout(const std::string& path, const std::string& content) {
  if (path.empty() || path == "-") {
    std::fwrite(content.data(), 1, content.size(), stdout);
    return;
  }
  write_file_uninterrupted(path, content);
}

CLI::Validator finite_number(double lo, double hi, bool above) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v)) return "must be a finite number, got " + text;
        if (above ? !(v > lo) : !(v >= lo)) return fmt::format("must be {} {:g}, got {}", above ? ">" : ">=", lo, text);
        if (!(v <= hi)) return fmt::format("must be <= {:g}, got {}", hi, text);
        return {};
      },
      above ? fmt::format("NUMBER > {:g}", lo) : fmt::format("NUMBER in [{:g}, {:g}]", lo, hi));
}

namespace {
bool decimal_digits(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}
}  // namespace

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && decimal_digits(text);
        // Leading zeros dropped: CLI11 reads 010 as octal 8 (a zero-padded --seed chose other streams).
        const std::size_t nonzero = text.find_first_not_of('0');
        const std::string plain = !digits ? text : nonzero == std::string::npos ? "0" : text.substr(nonzero);
        // 20 digits may exceed 2^64 - 1 = 18446744073709551615: compared as text of that length.
        if (!digits || plain.size() > 20 || (plain.size() == 20 && plain > "18446744073709551615"))
          return fmt::format("must be an integer in [0, 18446744073709551615], got {}",
                             text.empty() ? "nothing" : text);
        text = plain;
        return {};
      },
      "UINT");
}

CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::size_t first = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
        const bool digits =
            text.size() > first && text.size() - first <= 18 && decimal_digits(std::string_view(text).substr(first));
        // At most 18 digits: within long long, and beyond every bound used.
        const long long v = digits ? std::stoll(text) : 0;
        if (!digits || v < lo || v > hi)
          return fmt::format("must be an integer in [{}, {}], got {}", lo, hi, text.empty() ? "nothing" : text);
        // As plain decimal digits: CLI11 reads 010 as octal 8 (--steps 010 made 8 steps) and refuses 08.
        text = std::to_string(v);
        return {};
      },
      fmt::format("INT in [{}, {}]", lo, hi));
}

std::ifstream open_target_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(ErrorContext{path, {}, {}, {}, {}}, "is a directory, not a target file");
  std::ifstream file(path, std::ios::binary);
  if (!file)
    throw Error(ErrorContext{path, {}, {}, {}, {}},
                fmt::format("cannot open the target file: {}", std::strerror(errno)));
  return file;
}

void refuse_if_given(const CLI::Option* option, const std::string& why) {
  if (option->count() > 0) throw Error(ErrorContext{{}, {}, {}, option->get_name(), option->as<std::string>()}, why);
}

void require_arm_angle(const Robot& robot, ErrorContext where) {
  if (!has_arm_angle(robot))
    throw Error(std::move(where),
                fmt::format("robot '{}' has no arm angle (class {}): it is for 7-joint arms with a spherical "
                            "shoulder and wrist",
                            robot.name(), to_string(classify(robot))));
}

int held_joint(const Robot& robot, int hold_joint, ErrorContext where) {
  const int n = static_cast<int>(robot.dof());
  if (hold_joint > n)
    throw Error(std::move(where), fmt::format("robot '{}' has {} joints: --hold-joint is 1 to {}", robot.name(), n, n));
  if (hold_joint > 0) return hold_joint - 1;
  if (const int j = default_held_joint(robot); j >= 0) return j;
  throw Error(std::move(where),
              fmt::format("robot '{}' holds no joint by default (class {}): give --hold-joint (only a 7-joint arm "
                          "with a spherical shoulder and wrist holds joint {} unless told)",
                          robot.name(), to_string(classify(robot)),
                          default_held_joint(KinematicClass::spherical_shoulder_wrist) + 1));
}

Eigen::VectorXd joints_from_cli(const Robot& robot, const std::vector<double>& values, const std::string& option) {
  if (values.size() != robot.dof())
    throw Error(ErrorContext{{}, {}, {}, option, fmt::format("{} values", values.size())},
                fmt::format("{} needs exactly {} joint values for {}", option, robot.dof(), robot.name()));
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]))
      throw Error(ErrorContext{{}, {}, static_cast<int>(i) + 1, option, fmt::format("{}", values[i])},
                  "must be finite");
    q[static_cast<Eigen::Index>(i)] = values[i];
  }
  return io::from_robot_units(robot, q);
}

nlohmann::ordered_json to_json(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

nlohmann::ordered_json units_json(const Robot& robot) {
  return {{"length", to_string(robot.units().length)}, {"angle", to_string(robot.units().angle)}};
}

nlohmann::ordered_json pose_json(const Robot& robot, const Transform& pose) {
  const Units& u = robot.units();
  // As a file would say them (io::as_written, io::angles_as_written): a base at abc [15, 30, 45] deg
  // read 14.999999999999998, 29.999999999999996 and 44.99999999999999, and a zero angle -0.0.
  Eigen::Vector3d p = pose.translation();
  for (int i = 0; i < 3; ++i) p[i] = io::as_written(p[i], u.length_to_si());
  const Eigen::Vector3d abc = io::angles_as_written(pose.linear(), u);
  const Eigen::Vector4d quat = quaternion_from_rotation(pose.linear());
  nlohmann::ordered_json m = nlohmann::ordered_json::array();
  Eigen::Matrix4d mat = pose.matrix();
  mat.block<3, 1>(0, 3) /= u.length_to_si();
  for (int r = 0; r < 4; ++r) m.push_back({mat(r, 0), mat(r, 1), mat(r, 2), mat(r, 3)});
  return {{"position", {p[0], p[1], p[2]}},
          {"abc", {abc[0], abc[1], abc[2]}},
          {"quaternion", {quat[0], quat[1], quat[2], quat[3]}},
          {"matrix", m}};
}

std::string join(const Eigen::VectorXd& v, int precision) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:.{}f}", i ? " " : "", v[i], precision);
  return out;
}

}  // namespace dhik::cli

namespace dhik::cli {

void add_solver_options(CLI::App& cmd, SolverChoice& c) {
  cmd.add_option("--solver", c.name,
                 "auto (the default: the closed form's solution nearest the start within the limits where the robot's "
                 "class has one, else lm), lm (damped least squares with restarts), jacobian (paper, Algorithm 1), "
                 "parallel (paper, Algorithm 2)")
      ->check(CLI::IsMember({"lm", "auto", "jacobian", "parallel"}));
  auto note = [&c](const char* option, bool parallel_only) {
    return [&c, option, parallel_only](const std::string& value) { c.given.push_back({option, value, parallel_only}); };
  };
  cmd.add_option("--attenuation", c.attenuation, "Paper solvers: alpha_t schedule")
      ->check(CLI::IsMember({"constant", "exponential", "error_ratio"}))
      ->each(note("--attenuation", false));
  cmd.add_option("--candidates", c.candidates, "Parallel solver: noisy Jacobians per step (m)")
      ->transform(integer_in(1, 1024))
      ->each(note("--candidates", true));
  cmd.add_option("--sigma", c.sigma, "Parallel solver: noise, as a fraction of the Jacobian's RMS entry")
      ->check(finite_number(0.0, 10.0))
      ->each(note("--sigma", true));
  cmd.add_option("--paper-tol", c.paper_tolerance,
                 "Paper solvers: stop when |X - X_final| < this (pose vector in the robot's units, the paper's eps_r); "
                 "0 = use --tol/--angle-tol")
      ->check(finite_number(0.0, 1e6))
      ->each(note("--paper-tol", false));
}

std::unique_ptr<Solver> make_solver(const SolverChoice& c) {
  const bool paper_solver = c.name == "jacobian" || c.name == "parallel";
  for (const auto& [option, value, parallel_only] : c.given) {
    if (parallel_only ? c.name != "parallel" : !paper_solver)
      throw Error(ErrorContext{{}, {}, {}, option, value},
                  fmt::format("{}; --solver {} does not use it",
                              parallel_only ? "the parallel solver's option (--solver parallel)"
                                            : "an option of the paper's solvers (--solver jacobian or parallel)",
                              c.name));
  }
  PaperOptions paper;
  paper.attenuation = c.attenuation == "constant"      ? Attenuation::constant
                      : c.attenuation == "error_ratio" ? Attenuation::error_ratio
                                                       : Attenuation::exponential;
  paper.pose_vector_tolerance = c.paper_tolerance;
  if (c.name == "jacobian") return std::make_unique<JacobianSolver>(paper);
  if (c.name == "parallel") {
    ParallelOptions p;
    p.paper = paper;
    p.candidates = c.candidates;
    p.sigma = c.sigma;
    p.threads = c.threads;
    return std::make_unique<ParallelSolver>(p);
  }
  LmOptions lm;
  lm.threads = c.threads;
  if (c.name == "auto") {
    AutoOptions a;
    a.lm = lm;
    a.locked_joint = c.locked_joint;
    a.locked_value = c.locked_value;
    a.arm_angle = c.arm_angle;
    return std::make_unique<AutoSolver>(a);
  }
  return std::make_unique<LmSolver>(lm);
}

}  // namespace dhik::cli

namespace dhik::cli {

void add_urdf_options(CLI::App& cmd, RobotArg& arg) {
  cmd.add_option("--base", arg.base, "URDF: the chain's base link (default: the root link)");
  cmd.add_option("--tip", arg.tip, "URDF: the chain's tip link (default: the one leaf with movable joints above it)");
  cmd.add_option("--units", arg.units, "URDF: the units to read and print values in (default m-rad)")
      ->check(CLI::IsMember({"m-rad", "mm-deg"}));
}

void add_robot_options(CLI::App& cmd, RobotArg& arg) {
  cmd.add_option("robot", arg.robot, "Built-in robot name, YAML robot file, or URDF file (.urdf)")->required();
  add_urdf_options(cmd, arg);
}

io::UrdfOptions urdf_options(const RobotArg& arg) {
  io::UrdfOptions o;
  o.base = arg.base;
  o.tip = arg.tip;
  if (arg.units == "mm-deg") o.units = Units{LengthUnit::mm, AngleUnit::deg};
  return o;
}

Robot load_robot(const RobotArg& arg) {
  // --units m-rad, the URDF default, is no different from leaving it out to the library: refused
  // here too, not ignored, on a robot that is no URDF file.
  if (!arg.units.empty() && !io::is_urdf_path(arg.robot))
    throw Error(ErrorContext{{}, {}, {}, "units", arg.robot},
                "the units option is for URDF robots (a path ending in .urdf), not for this one: a robot file "
                "declares its own units");
  Robot robot = io::load_robot(arg.robot, urdf_options(arg));
  // Said once per robot, though a command may load it twice (its checks, then its run).
  static std::set<std::string> told;
  if (!io::is_urdf_path(arg.robot) && told.insert(arg.robot).second)  // a URDF is in rad by definition
    for (const std::string& note : io::unit_notes(robot)) fmt::print(stderr, "dhik: note: {}: {}\n", arg.robot, note);
  return robot;
}
}  // namespace dhik::cli
