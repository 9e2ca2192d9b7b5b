// `dhik path`: follow a straight line or a list of poses continuously from a start configuration.
#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <iterator>

#include "common.hpp"

namespace dhik::cli {
namespace {

struct PathArgs {
  RobotArg robot;
  std::string waypoints, out, secondary = "near-start";
  std::vector<double> start, line;
  int steps = 100;
  double max_joint_step = -1;  // robot units (angle, or length for prismatic joints); < 0: PathOptions' 5 deg, 5 mm
  double tol = -1, angle_tol = -1;  // robot units; < 0: 1e-6 m and 1e-6 rad
  int max_depth = PathOptions{}.max_subdivision_depth;
  long long max_subdivisions = PathOptions{}.max_subdivisions;
  bool json = false, keep_branch = false, no_smooth = false, keep_subdivisions = false;
};

/// Branch labels are printed for non-redundant arms with a closed form.
bool labelled(const Robot& r) { return r.dof() <= 6 && classify(r) != KinematicClass::general; }

/// A waypoints file's poses: a target file's rows without seeds or a redundancy column (the path
/// takes neither: each point is solved from the previous one), at least one.
std::vector<Transform> read_waypoints(const std::string& path, const Robot& r) {
  std::ifstream file;
  if (path != "-") file = open_target_file(path);
  io::TargetReader reader(path == "-" ? std::cin : file, path == "-" ? "<stdin>" : path, r, false);
  std::vector<Transform> poses;
  for (std::vector<io::TargetRow> chunk; reader.read(8192, chunk);) {
    const io::TargetReader::Layout& layout = reader.layout();
    if (layout.start || layout.redundancy != io::RowRedundancy::none)
      throw Error(ErrorContext{reader.file(),
                               reader.header_line(),
                               {},
                               layout.start                                        ? "q1"
                               : layout.redundancy == io::RowRedundancy::arm_angle ? "arm_angle"
                                                                                   : "hold_value",
                               "(column)"},
                  "a waypoints file holds poses only: a path solves each point from the previous one, so seeds "
                  "(q1..qn) and arm_angle or hold_value columns are not used (give --secondary arm-angle to hold "
                  "the start's arm angle)");
    for (const io::TargetRow& row : chunk) {
      // Named by its line here, as ik --targets names it (the path would name the pose's index).
      if (row.request.target.translation().cwiseAbs().maxCoeff() > kFarthestTarget)
        throw Error(ErrorContext{reader.file(), row.line, {}, {}, {}}, "the pose is more than 1e9 m away");
      poses.push_back(row.request.target);
    }
  }
  if (poses.empty())
    throw Error(ErrorContext{reader.file(), {}, {}, "rows", "(none)"}, "the waypoints file has a header but no poses");
  return poses;
}

std::string csv(const Robot& r, const PathResult& p) {
  const Units& u = r.units();
  std::string s =
      "index,waypoint,fraction,status,position_error,orientation_error,max_step,max_step_joint,subdivisions";
  if (labelled(r)) s += ",shoulder,elbow,wrist";
  for (std::size_t i = 0; i < r.dof(); ++i) s += fmt::format(",q{}", i + 1);
  s += "\n";
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const PathPoint& pt = p.points[k];
    const double step_unit =
        pt.max_step_joint >= 0 ? u.joint_to_si(r.joints()[static_cast<std::size_t>(pt.max_step_joint)].type) : 1.0;
    s += fmt::format("{},{},{:.17g},{},{:.9g},{:.9g},{:.9g},{},{}", k, pt.waypoint, pt.fraction, to_string(pt.status),
                     pt.position_error / u.length_to_si(), pt.orientation_error / u.angle_to_si(),
                     pt.max_step / step_unit, pt.max_step_joint + 1, pt.subdivisions);
    if (labelled(r))
      s += fmt::format(",{},{},{}", shoulder_name(pt.branch.shoulder), elbow_name(pt.branch.elbow),
                       wrist_name(pt.branch.wrist));
    const Eigen::VectorXd q = io::to_robot_units(r, pt.q);
    for (Eigen::Index i = 0; i < q.size(); ++i) s += fmt::format(",{:.12g}", q[i]);
    s += "\n";
  }
  return s;
}

nlohmann::ordered_json json(const Robot& r, const PathResult& p, std::size_t waypoints) {
  const Units& u = r.units();
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const PathPoint& pt = p.points[k];
    const double step_unit =
        pt.max_step_joint >= 0 ? u.joint_to_si(r.joints()[static_cast<std::size_t>(pt.max_step_joint)].type) : 1.0;
    points.push_back({{"index", k},
                      {"waypoint", pt.waypoint},
                      {"fraction", pt.fraction},
                      {"status", to_string(pt.status)},
                      {"position_error", pt.position_error / u.length_to_si()},
                      {"orientation_error", pt.orientation_error / u.angle_to_si()},
                      {"max_step", pt.max_step / step_unit},
                      {"max_step_joint", pt.max_step_joint + 1},
                      {"subdivisions", pt.subdivisions},
                      {"q", to_json(io::to_robot_units(r, pt.q))}});
    if (labelled(r)) {
      auto name = [](int sign, const char* label) {
        return sign == 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(label);
      };
      points.back()["branch"] = {{"shoulder", name(pt.branch.shoulder, shoulder_name(pt.branch.shoulder))},
                                 {"elbow", name(pt.branch.elbow, elbow_name(pt.branch.elbow))},
                                 {"wrist", name(pt.branch.wrist, wrist_name(pt.branch.wrist))}};
    }
  }
  nlohmann::ordered_json doc = {{"robot", r.name()},
                                {"units", units_json(r)},
                                {"status", to_string(p.status)},
                                {"waypoints", waypoints},
                                {"followed", std::ranges::count(p.points, 1.0, &PathPoint::fraction)}};
  if (!p.ok()) {
    doc["failed_index"] = p.failed_index;
    doc["issue"] = to_string(p.issue);
    doc["joint"] = p.joint >= 0 ? nlohmann::ordered_json(p.joint + 1) : nlohmann::ordered_json(nullptr);
    doc["message"] = p.message;
  }
  if (labelled(r)) doc["branch_changes"] = p.branch_changes;
  doc["iterations"] = p.iterations;
  doc["time_us"] = p.time_us;
  doc["points"] = points;
  return doc;
}

int run(const PathArgs& a) {
  const Robot r = load_robot(a.robot);
  const Units& u = r.units();
  const Eigen::VectorXd start = joints_from_cli(r, a.start, "--start");
  std::vector<Transform> poses;
  if (!a.line.empty()) {
    for (const double v : a.line)
      if (!std::isfinite(v)) throw Error(ErrorContext{{}, {}, {}, "--line", fmt::format("{}", v)}, "must be finite");
    const Transform to = transform_from_xyz_abc(Eigen::Vector3d(a.line[0], a.line[1], a.line[2]) * u.length_to_si(),
                                                Eigen::Vector3d(a.line[3], a.line[4], a.line[5]) * u.angle_to_si());
    if (to.translation().cwiseAbs().maxCoeff() > kFarthestTarget)  // the line's end: its poses lie before it
      throw Error(ErrorContext{{}, {}, {}, "--line", fmt::format("{} {} {}", a.line[0], a.line[1], a.line[2])},
                  "the target is more than 1e9 m away");
    poses = line_poses(fk(r, start), to, a.steps);
    poses.erase(poses.begin());  // the start's own pose is where the path begins
  } else {
    poses = read_waypoints(a.waypoints, r);
  }
  PathOptions o;
  // Given, one number in the robot's units for both kinds (its angle and length units); not given,
  // the library's 5 deg and 5 mm, whatever the units (a robot in m and rad would get 5 rad and 5 m).
  if (a.max_joint_step > 0) {
    o.max_revolute_step = a.max_joint_step * u.angle_to_si();
    o.max_prismatic_step = a.max_joint_step * u.length_to_si();
  }
  if (a.tol > 0) o.position_tolerance = a.tol * u.length_to_si();
  if (a.angle_tol > 0) o.orientation_tolerance = a.angle_tol * u.angle_to_si();
  o.max_subdivision_depth = a.max_depth;
  o.max_subdivisions = a.max_subdivisions;
  o.branch_labels = labelled(r);
  o.keep_branch = a.keep_branch;
  o.smooth = !a.no_smooth;
  o.keep_subdivisions = a.keep_subdivisions;
  o.secondary = secondary_goal(a.secondary).value_or(SecondaryGoal::near_start);  // checked by CLI11
  if (o.secondary == SecondaryGoal::arm_angle)
    require_arm_angle(r, ErrorContext{{}, {}, {}, "--secondary", a.secondary});
  if (o.secondary == SecondaryGoal::arm_angle && !std::isfinite(arm_angle(r, start)))
    throw Error(ErrorContext{{}, {}, {}, "--start", {}},
                "the start's arm angle is not defined (its elbow is stretched or folded): --secondary arm-angle "
                "holds it");
  IkWorkspace ws(r);
  const PathResult p = solve_path(r, poses, start, o, ws);
  if (p.status == PathStatus::invalid_input)
    throw Error(ErrorContext{{},
                             {},
                             {},
                             p.message.rfind("start", 0) == 0 ? "--start"
                             : a.line.empty()                 ? "--waypoints"
                                                              : "--line",
                             {}},
                p.message);
  const std::string text =
      a.json ? json(r, p, poses.size()).dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n"
             : csv(r, p);
  if (a.out.empty())
    fmt::print("{}", text);
  else
    write_file_uninterrupted(a.out, text);
  // One row per waypoint: where a step was subdivided, a row may step further than the step checked
  // (not where smoothing evened the steps out on a redundant arm: it keeps them within it).
  const auto subdivided = std::ranges::max_element(p.points, {}, [](const PathPoint& pt) { return pt.subdivisions; });
  auto part = [&](const PathPoint& pt) {  // of the step allowed
    return pt.max_step /
           (r.joints()[static_cast<std::size_t>(std::max(pt.max_step_joint, 0))].type == JointType::revolute
                ? o.max_revolute_step
                : o.max_prismatic_step);
  };
  const auto widest = std::ranges::max_element(p.points, {}, part);
  if (!a.keep_subdivisions && subdivided != p.points.end() && subdivided->subdivisions > 0 && part(*widest) > 1.0) {
    const JointType type = r.joints()[static_cast<std::size_t>(std::max(widest->max_step_joint, 0))].type;
    fmt::print(stderr,
               "dhik: note: steps were subdivided (up to {} poses between two waypoints), so rows step up to {:.4g} "
               "{} (joint {}, waypoint {}); --keep-subdivisions outputs every point solved, each within the step\n",
               subdivided->subdivisions, widest->max_step / u.joint_to_si(type),
               type == JointType::revolute ? to_string(u.angle) : to_string(u.length), widest->max_step_joint + 1,
               widest->waypoint);
  }
  if (p.ok())
    fmt::print(stderr, "dhik: path followed: {} waypoints{}, {} iterations, {:.1f} us\n", poses.size(),
               a.keep_subdivisions ? fmt::format(" ({} points)", p.points.size()) : "", p.iterations, p.time_us);
  else
    fmt::print(stderr, "dhik: path discontinuous at waypoint {} of {} ({}{}): {}\n", p.failed_index, poses.size(),
               to_string(p.issue), p.joint >= 0 ? fmt::format(", joint {}", p.joint + 1) : "", p.message);
  return p.ok() ? kExitOk : kExitNotConverged;
}

}  // namespace

void add_path(CLI::App& app, Outcome& out) {
  auto* cmd = app.add_subcommand(
      "path", "Follow a straight line (--line) or a list of poses (--waypoints) continuously from --start");
  auto a = std::make_shared<PathArgs>();
  add_robot_options(*cmd, a->robot);
  cmd->add_option("--start", a->start, "Start configuration q1 ... qn (robot units)")->required();
  auto* line = cmd->add_option("--line", a->line, "Straight line to x y z A B C (robot units), orientation slerped")
                   ->expected(6);
  auto* waypoints = cmd->add_option("--waypoints", a->waypoints, "Target CSV (as --targets takes it): poses in order");
  line->excludes(waypoints);
  auto* steps = cmd->add_option("--steps", a->steps, "--line: the number of steps (default 100)")
                    ->transform(integer_in(1, 10000000));
  cmd->add_option("--max-joint-step", a->max_joint_step,
                  "Largest joint step between points, in the robot's units (its angle unit; its length unit for "
                  "prismatic joints; default 5 deg and 5 mm); larger steps are subdivided")
      ->check(finite_number(0, std::numeric_limits<double>::max(), true));
  cmd->add_option("--max-depth", a->max_depth, "Subdivisions of a step, at most this deep")
      ->transform(integer_in(0, 30));
  cmd->add_option("--max-subdivisions", a->max_subdivisions,
                  "The most subdivisions along the whole path (default 1000000); a path that needs more stops with "
                  "issue subdivision_limit")
      ->transform(integer_in(0, 1000000000));
  auto* secondary =
      cmd->add_option("--secondary", a->secondary,
                      "Redundant robots: near-start, mid-limits or manipulability; arm-angle (7-DoF arms with a "
                      "spherical shoulder and wrist): the start's arm angle held, every pose in closed form")
          ->check(CLI::IsMember({"near-start", "mid-limits", "manipulability", "arm-angle"}));
  cmd->add_option("--tol", a->tol, "Position tolerance in the robot's length unit (default 1e-6 m)")
      ->check(finite_number(0, std::numeric_limits<double>::max(), true));
  cmd->add_option("--angle-tol", a->angle_tol, "Orientation tolerance in the robot's angle unit (default 1e-6 rad)")
      ->check(finite_number(0, std::numeric_limits<double>::max(), true));
  cmd->add_option("--out", a->out, "Write the rows here (atomically) instead of stdout");
  auto* keep_branch =
      cmd->add_flag("--keep-branch", a->keep_branch,
                    "Non-redundant arms with a closed form: stop where the branch (shoulder, elbow, wrist) changes, "
                    "which a continuous path does only through a singularity");
  auto* no_smooth =
      cmd->add_flag("--no-smooth", a->no_smooth,  // not CLI11's "!": its help said --no-smooth{false}
                    "Redundant robots: every point the solution nearest the previous one, without evening out runs of "
                    "large steps");
  cmd->add_flag("--keep-subdivisions", a->keep_subdivisions,
                "Output every point solved, the subdivisions too (waypoint and fraction say where each lies), so "
                "that every row steps at most --max-joint-step from the row before");
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a, &out, steps, secondary, keep_branch, no_smooth] {
    if (a->line.empty() && a->waypoints.empty())
      throw Error(ErrorContext{{}, {}, {}, "--line", "(none)"}, "give the path with --line or --waypoints");
    // Options the path would not use are refused, not ignored.
    if (a->line.empty()) refuse_if_given(steps, "--steps divides --line: a waypoints file gives its own poses");
    const Robot r = load_robot(a->robot);
    if (r.dof() <= 6) {
      if (a->secondary != "arm-angle")  // that one names what the robot lacks (run: require_arm_angle)
        refuse_if_given(secondary,
                        fmt::format("--secondary picks a redundant arm's null-space goal; {} has {} joints, none to "
                                    "spare for a pose",
                                    r.name(), r.dof()));
      refuse_if_given(no_smooth, fmt::format("--no-smooth is for redundant arms; {} has {} joints", r.name(), r.dof()));
    }
    if (!labelled(r))
      refuse_if_given(keep_branch,
                      fmt::format("--keep-branch follows the closed form's branches: {} has none (class {}, {} "
                                  "joints)",
                                  r.name(), to_string(classify(r)), r.dof()));
    out.exit_code = run(*a);
  });
}

}  // namespace dhik::cli
