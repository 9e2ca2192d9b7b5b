#include <fmt/format.h>

#include "common.hpp"
#include "viewer.hpp"

#ifndef DHIK_HAVE_VIEWER
#define DHIK_HAVE_VIEWER 0
#endif

namespace dhik::cli {
namespace {

struct ViewArgs {
  RobotArg robot;
  std::string out, title, configurations, path;
  std::vector<double> q, pose;
  bool all = false;
};

/// Every IK solution of the target, for --all, labelled with its number, its branch and whether it
/// lies within the limits: the set `dhik ik --all` prints for the same target.
std::vector<view::Configuration> all_solutions(const Robot& robot, const IkRequest& request) {
  const IkSolutions sols = solve_all(robot, request);
  if (sols.status == IkStatus::invalid_input)
    throw Error(ErrorContext{{}, {}, {}, "--all", "(flag)"}, std::string(sols.message()));
  std::vector<view::Configuration> out;
  out.reserve(sols.size());
  for (std::size_t k = 0; k < sols.size(); ++k) {
    const IkSolution& s = sols[k];
    std::string label = fmt::format("solution {} of {}", k + 1, sols.size());
    if (s.branch.shoulder != 0) label += fmt::format(", shoulder {}", shoulder_name(s.branch.shoulder));
    if (s.branch.elbow != 0) label += fmt::format(", elbow {}", elbow_name(s.branch.elbow));
    if (s.branch.wrist != 0) label += fmt::format(", wrist {}", wrist_name(s.branch.wrist));
    if (!s.within_limits) label += " (outside the limits)";
    out.push_back({std::move(label), s.q, 0, 0});
  }
  if (out.empty())
    fmt::print(stderr, "dhik: --all: no solution ({}, {})\n", to_string(sols.method), to_string(sols.status));
  return out;
}

/// The page: the template with the data and the bundle put in. One pass, so that neither text can
/// put a placeholder into the other.
std::string page_html(const std::string& data_json) {
#if DHIK_HAVE_VIEWER
  const std::string& page = viewer_page_html();
  const std::string data_mark = "/*DHIK_DATA*/", bundle_mark = "/*DHIK_BUNDLE*/";
  const std::size_t data_at = page.find(data_mark), bundle_at = page.find(bundle_mark);
  if (data_at == std::string::npos || bundle_at == std::string::npos || data_at > bundle_at)
    throw Error(ErrorContext{{}, {}, {}, "viewer", "page.html"}, "the embedded page lacks its placeholders");
  std::string out = page.substr(0, data_at);
  out += data_json;
  out.append(page, data_at + data_mark.size(), bundle_at - data_at - data_mark.size());
  out += viewer_bundle_js();
  out.append(page, bundle_at + bundle_mark.size());
  return out;
#else
  (void)data_json;
  return {};
#endif
}

int run_view(const ViewArgs& a) {
  // The inputs are read and checked first, so that a bad file is named whether or not this dhik has
  // the viewer.
  const Robot r = load_robot(a.robot);
  const Units& u = r.units();
  view::Scene scene;
  scene.title = a.title.empty() ? fmt::format("dhik view: {}", r.name()) : a.title;
  int exit_code = kExitOk;
  if (!a.q.empty()) scene.configurations.push_back({"--q", joints_from_cli(r, a.q, "--q"), 0, 0});
  if (!a.pose.empty()) {
    for (const double v : a.pose)
      if (!std::isfinite(v)) throw Error(ErrorContext{{}, {}, {}, "--pose", fmt::format("{}", v)}, "must be finite");
    IkRequest req;
    req.target = transform_from_xyz_abc(Eigen::Vector3d(a.pose[0], a.pose[1], a.pose[2]) * u.length_to_si(),
                                        Eigen::Vector3d(a.pose[3], a.pose[4], a.pose[5]) * u.angle_to_si());
    req.time_budget_s = 0;  // iterations only, so that the page is the same every time
    scene.target = req.target;
    scene.target_label = fmt::format("--pose {}", fmt::join(a.pose, " "));
    const IkResult res = AutoSolver{}.solve(r, req);
    if (res.status == IkStatus::invalid_input)
      throw Error(ErrorContext{{}, {}, {}, "--pose", scene.target_label}, std::string(res.message()));
    scene.configurations.push_back({fmt::format("IK (auto): {}", to_string(res.status)), res.q, 0, 0});
    if (!res.ok()) {
      fmt::print(stderr, "dhik: IK did not converge ({}); the view shows the closest configuration found\n",
                 to_string(res.status));
      exit_code = kExitNotConverged;
    }
    if (a.all)
      for (view::Configuration& c : all_solutions(r, req)) scene.configurations.push_back(std::move(c));
  } else if (a.all) {
    throw Error(ErrorContext{{}, {}, {}, "--all", "(flag)"}, "needs a target: give --pose x y z A B C");
  }
  if (!a.configurations.empty()) {
    view::ConfigurationTable t = view::load_configurations_csv(a.configurations, r);
    for (view::Configuration& c : t.rows) scene.configurations.push_back(std::move(c));
    if (!t.skipped_lines.empty())
      fmt::print(stderr, "dhik: {}: skipped {} rows without joint values (lines {})\n", a.configurations,
                 t.skipped_lines.size(), fmt::join(t.skipped_lines, ", "));
  }
  if (!a.path.empty()) {
    view::ConfigurationTable t = view::load_path_csv(a.path, r);
    scene.path = std::move(t.rows);
    scene.path_time_label = t.time_label;
    if (!t.skipped_lines.empty())
      fmt::print(stderr, "dhik: {}: skipped {} rows without joint values (lines {})\n", a.path, t.skipped_lines.size(),
                 fmt::join(t.skipped_lines, ", "));
  }
  const std::string data = view::scene_json(r, scene);
  if (!DHIK_HAVE_VIEWER)
    throw Error(
        ErrorContext{{}, {}, {}, "view", "DHIK_BUILD_VIEWER=OFF"},
        "this dhik was built without the viewer (DHIK_BUILD_VIEWER=OFF, or AUTO with node or web/node_modules "
        "missing when it was configured): run `npm ci --prefix web` (scripts/deps.sh does), configure again and "
        "build");
  const std::string html = page_html(data);
  write_file_uninterrupted(a.out, html);
  const std::size_t shown = scene.configurations.size() + (scene.configurations.empty() && scene.path.empty());
  fmt::print(stderr, "dhik: wrote {} ({}: {} configuration{}{}{}, {} KB)\n", a.out, r.name(), shown,
             shown == 1 ? "" : "s", scene.path.empty() ? "" : fmt::format(", a path of {} steps", scene.path.size()),
             scene.target ? ", a target" : "", (html.size() + 512) / 1024);
  return exit_code;
}

}  // namespace

void add_view(CLI::App& app, Outcome& out) {
  auto* cmd = app.add_subcommand(
      "view",
      "A 3D view of the arm in one self-contained HTML file (opens from file://, no network): sliders per "
      "joint, the target and IK solution, configurations to switch between, a path to animate");
  auto a = std::make_shared<ViewArgs>();
  add_robot_options(*cmd, a->robot);
  cmd->add_option("--q", a->q, "Joint values q1 ... qn to show (robot units)");
  cmd->add_option("--pose", a->pose, "A target x y z A B C (robot units): drawn, and solved with the default solver")
      ->expected(6);
  cmd->add_flag("--all", a->all, "With --pose: every IK solution (as dhik ik --all), to switch between");
  cmd->add_option("--configurations", a->configurations,
                  "CSV of configurations to switch between: columns q1..qn (robot units), optional label");
  cmd->add_option("--path", a->path,
                  "CSV of a path to animate with a time slider: columns q1..qn (robot units), optional time");
  cmd->add_option("--title", a->title, "The page's title");
  cmd->add_option("-o,--out", a->out, "The HTML file to write (atomically)")->required();
  cmd->callback([a, &out] { out.exit_code = run_view(*a); });
}

}  // namespace dhik::cli
