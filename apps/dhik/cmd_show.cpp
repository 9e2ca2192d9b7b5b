#include <fmt/format.h>

#include <algorithm>

#include "common.hpp"

namespace dhik::cli {
namespace {

/// How consecutive joint axes relate at q = 0 (geometry.hpp's tolerances: 1e-10 rad, 1e-10 m).
std::vector<AxisPair> consecutive_axes(const Robot& r) {
  const std::vector<Line> axes = joint_axes(r);
  std::vector<AxisPair> pairs;
  for (std::size_t i = 0; i + 1 < axes.size(); ++i) pairs.push_back(relate(axes[i], axes[i + 1]));
  return pairs;
}

nlohmann::ordered_json axes_json(const Robot& r) {
  const double L = r.units().length_to_si(), A = r.units().angle_to_si();
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  const auto pairs = consecutive_axes(r);
  for (std::size_t i = 0; i < pairs.size(); ++i)
    out.push_back({{"joints", {i + 1, i + 2}},
                   {"relation", to_string(pairs[i].relation)},
                   {"angle", pairs[i].angle / A},
                   {"distance", pairs[i].distance / L}});
  return out;
}

void print_axes(const Robot& r) {
  const auto pairs = consecutive_axes(r);
  if (pairs.empty()) return;
  const Units& u = r.units();
  fmt::print("\naxes at q = 0 (consecutive joints):\n");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const AxisPair& p = pairs[i];
    std::string detail;
    const std::string angle = fmt::format("{:.6g} {}", p.angle / u.angle_to_si(), to_string(u.angle));
    const std::string distance = fmt::format("{:.6g} {}", p.distance / u.length_to_si(), to_string(u.length));
    switch (p.relation) {
      case AxisRelation::coincident:
        detail = p.angle > 1.5 ? "opposite directions" : "same direction";
        break;
      case AxisRelation::parallel:
        detail = fmt::format("{} apart{}", distance, p.angle > 1.5 ? ", opposite directions" : "");
        break;
      case AxisRelation::intersecting:
        detail = fmt::format("at {}", angle);
        break;
      case AxisRelation::skew:
        detail = fmt::format("{} apart, at {}", distance, angle);
        break;
    }
    fmt::print("  {:>2}-{:<2} {:<12} {}\n", i + 1, i + 2, to_string(p.relation), detail);
  }
}

}  // namespace

void add_show(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand("show", "Show a robot's D-H table, joint types, limits and units");
  auto robot_arg = std::make_shared<RobotArg>();
  auto json = std::make_shared<bool>(false);
  add_robot_options(*cmd, *robot_arg);
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([robot_arg, json] {
    const Robot r = load_robot(*robot_arg);
    const Units& u = r.units();
    const double L = u.length_to_si(), A = u.angle_to_si();
    if (*json) {
      nlohmann::ordered_json joints = nlohmann::ordered_json::array();
      for (const auto& j : r.joints()) {
        // As the file says them: 15 deg, not the quotient 14.999999999999998 of its SI value.
        nlohmann::ordered_json jj = {{"name", j.name},
                                     {"type", to_string(j.type)},
                                     {"a", io::as_written(j.dh.a, L)},
                                     {"alpha", io::as_written(j.dh.alpha, A)},
                                     {"d", io::as_written(j.dh.d, L)},
                                     {"theta", io::as_written(j.dh.theta, A)}};
        const double unit = u.joint_to_si(j.type);
        if (j.limits)
          jj["limits"] = {io::as_written(j.limits->lower, unit), io::as_written(j.limits->upper, unit)};
        else
          jj["limits"] = nullptr;
        joints.push_back(jj);
      }
      const nlohmann::ordered_json doc = {{"robot", r.name()},
                                          {"source", r.source()},
                                          {"dof", r.dof()},
                                          {"convention", to_string(r.convention())},
                                          {"units", units_json(r)},
                                          {"kinematic_class", to_string(r.kinematic_class())},
                                          {"joints", joints},
                                          {"base", pose_json(r, r.base())},
                                          {"tool", pose_json(r, r.tool())},
                                          {"axes", axes_json(r)}};
      fmt::print("{}\n", doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
      return;
    }
    fmt::print("robot:      {}\nsource:     {}\nDoF:        {}\nconvention: {} ({})\nunits:      {}, {}\n", r.name(),
               r.source(), r.dof(), to_string(r.convention()),
               r.convention() == DhConvention::standard ? "RotZ(theta) TransZ(d) TransX(a) RotX(alpha)"
                                                        : "RotX(alpha) TransX(a) RotZ(theta) TransZ(d)",
               to_string(u.length), to_string(u.angle));
    fmt::print("kinematics: {} ({})\n\n", to_string(r.kinematic_class()), describe(r.kinematic_class()));
    std::size_t width = 8;  // the name column fits the longest name (URDF names run long)
    for (const Joint& j : r.joints()) width = std::max(width, j.name.size());
    fmt::print("{:>3} {:<{}} {:<9} {:>10} {:>10} {:>10} {:>10}   limits\n", "#", "name", width, "type", "theta", "d",
               "a", "alpha");
    for (std::size_t i = 0; i < r.dof(); ++i) {
      const Joint& j = r.joints()[i];
      const double unit = u.joint_to_si(j.type);
      const std::string lim =
          j.limits ? fmt::format("[{:g}, {:g}]", j.limits->lower / unit, j.limits->upper / unit) : "continuous";
      const std::string theta = j.type == JointType::revolute ? fmt::format("q{}{:+g}", i + 1, j.dh.theta / A)
                                                              : fmt::format("{:g}", j.dh.theta / A);
      const std::string d =
          j.type == JointType::prismatic ? fmt::format("q{}{:+g}", i + 1, j.dh.d / L) : fmt::format("{:g}", j.dh.d / L);
      fmt::print("{:>3} {:<{}} {:<9} {:>10} {:>10} {:>10g} {:>10g}   {}\n", i + 1, j.name, width, to_string(j.type),
                 theta, d, j.dh.a / L, j.dh.alpha / A, lim);
    }
    if (!r.base_is_identity() || !r.tool_is_identity()) {
      auto show = [&](const char* what, const Transform& t) {
        fmt::print("{}: xyz [{}] abc [{}]\n", what, join(t.translation() / L), join(abc_from_rotation(t.linear()) / A));
      };
      fmt::print("\n");
      show("base", r.base());
      show("tool", r.tool());
    }
    print_axes(r);
  });
}

}  // namespace dhik::cli
