#include <fmt/format.h>

#include "common.hpp"

namespace dhik::cli {

void add_robots(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand("robots", "List the built-in robots");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([json] {
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const auto& name : io::builtin_robot_names()) {
      const Robot r = io::load_robot(name);
      if (*json) {
        arr.push_back(
            {{"name", name}, {"dof", r.dof()}, {"convention", to_string(r.convention())}, {"source", r.source()}});
      } else {
        std::string types;
        for (const auto& j : r.joints()) types += j.type == JointType::revolute ? 'R' : 'P';
        fmt::print("{:<10} {} DoF  {:<7}  {:<8}  {}\n", name, r.dof(), types, to_string(r.convention()), r.source());
      }
    }
    if (*json)
      fmt::print("{}\n", nlohmann::ordered_json{{"robots", arr}}.dump(
                             2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
  });
}

}  // namespace dhik::cli
