#include <fmt/format.h>

#include "common.hpp"

namespace dhik::cli {

void add_fk(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand("fk", "Forward kinematics: the tool pose at joint values q1 ... qn (robot units)");
  auto robot_arg = std::make_shared<RobotArg>();
  auto q_arg = std::make_shared<std::vector<double>>();
  auto json = std::make_shared<bool>(false);
  auto frames = std::make_shared<bool>(false);
  add_robot_options(*cmd, *robot_arg);
  cmd->add_option("q", *q_arg, "Joint values in the robot's units")->required();
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->add_flag("--frames", *frames, "Also print every joint frame");
  cmd->callback([=] {
    const Robot r = load_robot(*robot_arg);
    const Eigen::VectorXd q = joints_from_cli(r, *q_arg, "q");
    Workspace ws(r);
    const Transform pose = fk_frames(r, q, ws);
    if (*json) {
      // q as given (io::as_written): 30 deg read back 29.999999999999996 through the SI value.
      Eigen::VectorXd said(q.size());
      for (Eigen::Index i = 0; i < q.size(); ++i)
        said[i] = io::as_written(q[i], r.units().joint_to_si(r.joints()[static_cast<std::size_t>(i)].type));
      nlohmann::ordered_json doc = {{"robot", r.name()}, {"units", units_json(r)}, {"q", to_json(said)}};
      doc.update(pose_json(r, pose));
      if (*frames) {
        nlohmann::ordered_json fr = nlohmann::ordered_json::array();
        for (const auto& f : ws.frames()) fr.push_back(pose_json(r, f));
        doc["frames"] = fr;
      }
      fmt::print("{}\n", doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
      return;
    }
    const nlohmann::ordered_json p = pose_json(r, pose);
    const Units& u = r.units();
    fmt::print("robot:      {} ({}, {})\n", r.name(), to_string(u.length), to_string(u.angle));
    fmt::print("q:          {}\n", join(io::to_robot_units(r, q)));
    fmt::print("position:   {:.6f} {:.6f} {:.6f}\n", p["position"][0].get<double>(), p["position"][1].get<double>(),
               p["position"][2].get<double>());
    fmt::print("A B C:      {:.6f} {:.6f} {:.6f}   (R = RotZ(A) RotY(B) RotX(C))\n", p["abc"][0].get<double>(),
               p["abc"][1].get<double>(), p["abc"][2].get<double>());
    fmt::print("quaternion: {:.9f} {:.9f} {:.9f} {:.9f}   (w x y z)\n", p["quaternion"][0].get<double>(),
               p["quaternion"][1].get<double>(), p["quaternion"][2].get<double>(), p["quaternion"][3].get<double>());
    fmt::print("matrix:\n");
    for (const auto& row : p["matrix"])
      fmt::print("  {:12.6f} {:12.6f} {:12.6f} {:14.6f}\n", row[0].get<double>(), row[1].get<double>(),
                 row[2].get<double>(), row[3].get<double>());
    if (*frames) {
      for (std::size_t i = 0; i < ws.frames().size(); ++i)
        fmt::print("frame {}: xyz [{}] abc [{}]\n", i, join(ws.frames()[i].translation() / u.length_to_si()),
                   join(abc_from_rotation(ws.frames()[i].linear()) / u.angle_to_si()));
    }
  });
}

}  // namespace dhik::cli
