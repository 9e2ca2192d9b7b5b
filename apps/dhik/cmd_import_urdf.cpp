#include <fmt/format.h>

#include <cstdio>

#include "common.hpp"

namespace dhik::cli {
namespace {

struct ImportArgs {
  RobotArg robot;
  std::string convention = "standard";
  std::string out;
  double snap_angle = io::kUrdfSnapAngle, snap_length = io::kUrdfSnapLength, max_offset = 0.0;
  bool no_snap = false, json = false;
};

/// An angle (rad) or a length (m) in the robot's units, with the unit: the summary's and the file
/// comment's numbers are in the units the robot file is written in.
std::string angle_text(const Units& u, double rad, const char* format = "{:.3g}") {
  return fmt::format(fmt::runtime(format), rad / u.angle_to_si()) + " " + to_string(u.angle);
}
std::string length_text(const Units& u, double m, const char* format = "{:.3g}") {
  return fmt::format(fmt::runtime(format), m / u.length_to_si()) + " " + to_string(u.length);
}

std::string snapping(const io::UrdfOptions& o, const Units& u) {
  return fmt::format("within {} and {}", angle_text(u, o.snap_angle, "{:g}"), length_text(u, o.snap_length, "{:g}"));
}

std::string summary(const io::UrdfImport& imp, const io::UrdfOptions& o) {
  const Robot& r = imp.robot;
  std::string names;
  for (const Joint& j : r.joints()) names += (names.empty() ? "" : ", ") + j.name;
  std::string s = fmt::format("urdf:       {}\nchain:      {} -> {}, {} joints ({})\nconvention: {}\n", imp.file,
                              imp.base, imp.tip, r.dof(), names, to_string(r.convention()));
  const Units& u = r.units();
  s += o.snap ? fmt::format("snapping:   {}\n", snapping(o, u)) : "snapping:   off (exact to 1e-12)\n";
  s += fmt::format("residual:   {}, {} (largest FK deviation from the URDF chain, q = 0 and 1000 random q)\n",
                   length_text(u, imp.residual_position), angle_text(u, imp.residual_orientation));
  if (!imp.snapped.empty()) {
    s += "snapped:\n";
    for (const auto& line : imp.snapped) s += "  " + line + "\n";
  }
  return s;
}

}  // namespace

void add_import_urdf(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand(
      "import-urdf", "Convert the serial chain of a URDF file into a D-H robot file (printed, or written with -o)");
  auto a = std::make_shared<ImportArgs>();
  cmd->add_option("file", a->robot.robot, "URDF file")->required();
  add_urdf_options(*cmd, a->robot);
  cmd->add_option("--convention", a->convention, "D-H convention of the table (default standard)")
      ->check(CLI::IsMember({"standard", "modified"}));
  cmd->add_option("-o,--out", a->out, "Write the robot file here (atomically) instead of printing it");
  cmd->add_option(
         "--snap-angle", a->snap_angle,
         fmt::format("Snap geometry within this of parallel, perpendicular or a quarter turn, rad (default {:g})",
                     io::kUrdfSnapAngle))
      ->check(finite_number(0.0, 0.1));
  cmd->add_option("--snap-length", a->snap_length,
                  fmt::format("Snap axes within this of meeting and offsets within this of 0, m (default {:g})",
                              io::kUrdfSnapLength))
      ->check(finite_number(0.0, 0.1));
  cmd->add_flag("--no-snap", a->no_snap, "No snapping: the table is exact (to 1e-12) or the conversion refuses");
  cmd->add_option("--max-offset", a->max_offset,
                  "Refuse a D-H origin farther than this from its joint, m (default: 10 m or 10 x the chain's length)")
      ->check(finite_number(0.0, 1e4));
  cmd->add_flag("--json", a->json, "Print the summary as JSON (with the robot file as a string)");
  cmd->callback([a] {
    io::UrdfOptions o = urdf_options(a->robot);
    o.convention = a->convention == "modified" ? DhConvention::modified : DhConvention::standard;
    o.snap = !a->no_snap;
    o.snap_angle = a->snap_angle;
    o.snap_length = a->snap_length;
    o.max_offset = a->max_offset;
    const io::UrdfImport imp = io::import_urdf_file(a->robot.robot, o);
    const std::string comment = fmt::format(
        "Imported by dhik import-urdf from {}, links {} to {}, {} D-H.\n"
        "Snapping {}; FK residual against the URDF chain {}, {}.",
        imp.file, imp.base, imp.tip, to_string(o.convention), o.snap ? snapping(o, imp.robot.units()) : "off",
        length_text(imp.robot.units(), imp.residual_position), angle_text(imp.robot.units(), imp.residual_orientation));
    const std::string yaml = io::robot_yaml(imp.robot, comment);
    if (!a->out.empty()) write_file_uninterrupted(a->out, yaml);
    if (a->json) {
      const nlohmann::ordered_json doc = {{"urdf", imp.file},
                                          {"base", imp.base},
                                          {"tip", imp.tip},
                                          {"convention", to_string(o.convention)},
                                          {"dof", imp.robot.dof()},
                                          {"snap", o.snap},
                                          {"snap_angle", o.snap_angle},
                                          {"snap_length", o.snap_length},
                                          {"residual_position", imp.residual_position},
                                          {"residual_orientation", imp.residual_orientation},
                                          {"snapped", imp.snapped},
                                          {"out", a->out},
                                          {"robot_file", yaml}};
      fmt::print("{}\n", doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
      return;
    }
    if (a->out.empty()) {
      std::fwrite(yaml.data(), 1, yaml.size(), stdout);
      std::fflush(stdout);  // the file, then the summary, when both go to one terminal or pipe
      fmt::print(stderr, "{}", summary(imp, o));
    } else {
      fmt::print("{}written:    {}\n", summary(imp, o), a->out);
    }
  });
}

}  // namespace dhik::cli
