#include <fmt/format.h>

#include "common.hpp"

namespace dhik::cli {

void add_show(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand("show", "Show a robot's D-H table, joint types, limits and units");
  auto robot_arg = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("robot", *robot_arg, "Built-in robot name or YAML file")->required();
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([robot_arg, json] {
    const Robot r = io::load_robot(*robot_arg);
    const Units& u = r.units();
    const double L = u.length_to_si(), A = u.angle_to_si();
    if (*json) {
      nlohmann::ordered_json joints = nlohmann::ordered_json::array();
      for (const auto& j : r.joints()) {
        nlohmann::ordered_json jj = {{"name", j.name},          {"type", to_string(j.type)}, {"a", j.dh.a / L},
                                     {"alpha", j.dh.alpha / A}, {"d", j.dh.d / L},           {"theta", j.dh.theta / A}};
        const double unit = u.joint_to_si(j.type);
        if (j.limits)
          jj["limits"] = {j.limits->lower / unit, j.limits->upper / unit};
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
                                          {"tool", pose_json(r, r.tool())}};
      fmt::print("{}\n", doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
      return;
    }
    fmt::print("robot:      {}\nsource:     {}\nDoF:        {}\nconvention: {} ({})\nunits:      {}, {}\n", r.name(),
               r.source(), r.dof(), to_string(r.convention()),
               r.convention() == DhConvention::standard ? "RotZ(theta) TransZ(d) TransX(a) RotX(alpha)"
                                                        : "RotX(alpha) TransX(a) RotZ(theta) TransZ(d)",
               to_string(u.length), to_string(u.angle));
    fmt::print("kinematics: {} ({})\n\n", to_string(r.kinematic_class()), describe(r.kinematic_class()));
    fmt::print("{:>3} {:<8} {:<9} {:>10} {:>10} {:>10} {:>10}   limits\n", "#", "name", "type", "theta", "d", "a",
               "alpha");
    for (std::size_t i = 0; i < r.dof(); ++i) {
      const Joint& j = r.joints()[i];
      const double unit = u.joint_to_si(j.type);
      const std::string lim =
          j.limits ? fmt::format("[{:g}, {:g}]", j.limits->lower / unit, j.limits->upper / unit) : "continuous";
      const std::string theta = j.type == JointType::revolute ? fmt::format("q{}{:+g}", i + 1, j.dh.theta / A)
                                                              : fmt::format("{:g}", j.dh.theta / A);
      const std::string d =
          j.type == JointType::prismatic ? fmt::format("q{}{:+g}", i + 1, j.dh.d / L) : fmt::format("{:g}", j.dh.d / L);
      fmt::print("{:>3} {:<8} {:<9} {:>10} {:>10} {:>10g} {:>10g}   {}\n", i + 1, j.name, to_string(j.type), theta, d,
                 j.dh.a / L, j.dh.alpha / A, lim);
    }
    if (!r.base_is_identity() || !r.tool_is_identity()) {
      auto show = [&](const char* what, const Transform& t) {
        fmt::print("{}: xyz [{}] abc [{}]\n", what, join(t.translation() / L), join(abc_from_rotation(t.linear()) / A));
      };
      fmt::print("\n");
      show("base", r.base());
      show("tool", r.tool());
    }
  });
}

}  // namespace dhik::cli
