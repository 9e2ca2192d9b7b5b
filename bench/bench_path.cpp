// Path following on the protocol of issue 12, side by side with independent solves of the same
// waypoints in the same run.
//  1. Generated paths with a known continuous solution: a random configuration at least 10 deg inside
//     the limits, a second at most 30 deg away per joint, 200 joint-space points between them, their
//     FK poses the waypoints. Reported: paths followed fully, paths whose every step is within 3x the
//     generating step, the largest step ratio, generating configurations reproduced to 1e-6
//     (non-redundant robots), the median time per warm-started waypoint, and for the independent
//     solves (the default solver seeded with the previous solution, restarts allowed) the median
//     time and the count of jumps (a step above 5 deg, and above 10 deg).
//  2. Straight lines of 200 mm (1 mm steps, orientation kept) from random configurations: the
//     fraction followed fully, and the reasons for the rest.
//   build/bench/bench_path [--paths 100] [--lines 100] [--robots iiwa7,panda,ur5,puma560,stanford]
//                          [--secondary near-start|mid-limits|manipulability|arm-angle]
#include <fmt/format.h>

#include <chrono>
#include <map>
#include <thread>

#include "bench_common.hpp"
#include "dhik/dhik.hpp"

namespace {

using namespace dhik;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Eigen::VectorXd inside(const Robot& r, Rng& rng, double margin) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(r.dof()));
  for (std::size_t i = 0; i < r.dof(); ++i) {
    const auto& lim = r.joints()[i].limits;
    q[static_cast<Eigen::Index>(i)] =
        lim ? rng.uniform(lim->lower + margin, lim->upper - margin) : rng.uniform(-std::numbers::pi, std::numbers::pi);
  }
  return q;
}

}  // namespace

int main(int argc, char** argv) try {
  int paths = 100, lines = 100;
  double tol = 1e-9;
  std::vector<std::string> robots;
  CLI::App app{"Path following: generated paths and straight lines"};
  app.add_option("--paths", paths, "Generated paths per robot");
  app.add_option("--lines", lines, "Straight lines per robot");
  app.add_option("--robots", robots, "Robots")->delimiter(',');
  app.add_option("--tol", tol, "Generated paths: position (m) and orientation (rad) tolerance");
  std::string secondary = "near-start";
  app.add_option("--secondary", secondary, "Redundant robots' secondary goal, as dhik path's")
      ->check(CLI::IsMember({"near-start", "mid-limits", "manipulability", "arm-angle"}));
  CLI11_PARSE(app, argc, argv);
  if (robots.empty()) robots = {"iiwa7", "panda", "ur5", "puma560", "stanford"};
  const double deg = std::numbers::pi / 180;
  // Generated paths at 1e-9 m and rad, so that q can be compared with the generating one to 1e-6
  // (q's error is the pose error over the smallest singular value of J); lines at the default 1e-6.
  PathOptions defaults;
  defaults.secondary = secondary_goal(secondary).value_or(SecondaryGoal::near_start);  // checked by CLI11
  PathOptions tight = defaults;
  tight.position_tolerance = tight.orientation_tolerance = tol;
  tight.max_iterations_per_pose = 200;
  fmt::print(
      "bench_path: {} generated paths of 200 points ({:g} m and rad) and {} lines of 200 mm (1e-6) per robot; "
      "secondary goal {}\n",
      paths, tol, lines, secondary);
  fmt::print("machine: {}, {} hardware threads\n\n", bench::cpu_model(), std::thread::hardware_concurrency());
  fmt::print("{:<9} {:>9} {:>10} {:>10} {:>11} {:>7} {:>11} {:>9} {:>10} {:>11} {:>9} {:>9}\n", "robot", "followed",
             "steps<=3x", "max ratio", "q to 1e-6", "flips", "us/point", "iter/pt", "indep us", "indep >5deg", ">10deg",
             "lines");
  std::map<std::string, std::map<std::string, int>> reasons, generated_reasons;
  for (const auto& name : robots) {
    const Robot r = io::load_robot(name);
    IkWorkspace ws(r);
    Rng rng(seed_from_text(name) ^ 12);
    const bool redundant = r.dof() > 6;
    int followed = 0, within3 = 0, reproduced = 0, jumps5 = 0, jumps10 = 0, independent = 0, flips = 0;
    const bool labelled = !redundant && classify(r) != KinematicClass::general;
    IkSolutions scratch(64);
    double worst = 0;
    std::vector<double> per_point, per_independent;
    long iterations = 0, points = 0;
    const LmSolver lm;
    for (int t = 0; t < paths; ++t) {
      const Eigen::VectorXd a = inside(r, rng, 10 * deg);
      Eigen::VectorXd b = a;
      for (Eigen::Index i = 0; i < b.size(); ++i) {
        const auto& lim = r.joints()[static_cast<std::size_t>(i)].limits;
        b[i] = a[i] + rng.uniform(-30 * deg, 30 * deg);
        if (lim) b[i] = std::clamp(b[i], lim->lower + 10 * deg, lim->upper - 10 * deg);
      }
      std::vector<Eigen::VectorXd> qs;
      std::vector<Transform> poses;
      for (int k = 0; k < 200; ++k) qs.push_back(a + (b - a) * (k / 199.0));
      for (int k = 1; k < 200; ++k) poses.push_back(fk(r, qs[static_cast<std::size_t>(k)]));
      const double generating = ((b - a) / 199.0).cwiseAbs().maxCoeff();
      const PathResult p = solve_path(r, poses, a, tight, ws);
      if (!p.ok()) ++generated_reasons[name][p.message];
      if (p.ok()) {
        ++followed;
        per_point.push_back(p.time_us / static_cast<double>(poses.size()));
        iterations += p.iterations;
        points += static_cast<long>(poses.size());
        double ratio = 0, q_err = 0;
        for (std::size_t k = 0; k < p.points.size(); ++k) {
          ratio = std::max(ratio, p.points[k].max_step / generating);
          q_err = std::max(q_err, (p.points[k].q - qs[k + 1]).cwiseAbs().maxCoeff());
        }
        worst = std::max(worst, ratio);
        within3 += ratio <= 3.0;
        reproduced += q_err <= 1e-6;
        if (labelled) {  // untimed: the same path with branch labels, against the generating q's labels
          PathOptions with_labels = tight;
          with_labels.branch_labels = true;
          const PathResult pl = solve_path(r, poses, a, with_labels, ws);
          for (std::size_t k = 0; k < pl.points.size(); ++k) {
            const Branch got = pl.points[k].branch, want = branch_of(r, qs[k + 1], ws, scratch);
            auto differ = [](int x, int y) { return x != 0 && y != 0 && x != y; };
            flips +=
                differ(got.shoulder, want.shoulder) || differ(got.elbow, want.elbow) || differ(got.wrist, want.wrist);
          }
        }
      }
      // The same waypoints solved one by one, each seeded with the previous answer.
      Eigen::VectorXd prev = a;
      IkRequest req;
      for (const Transform& pose : poses) {
        req.target = pose;
        req.start = prev;
        const auto t0 = std::chrono::steady_clock::now();
        const IkResult res = lm.solve(r, req, ws);
        per_independent.push_back(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
        const double step = (Eigen::VectorXd(res.q) - prev).cwiseAbs().maxCoeff();
        ++independent;
        jumps5 += step > 5 * deg;
        jumps10 += step > 10 * deg;
        prev = res.q;
      }
    }
    // Straight lines of 200 mm, 1 mm steps, the start's orientation kept.
    int lines_followed = 0;
    for (int t = 0; t < lines; ++t) {
      const Eigen::VectorXd q0 = inside(r, rng, 10 * deg);
      const Transform from = fk(r, q0);
      Eigen::Vector3d dir(rng.normal(), rng.normal(), rng.normal());
      dir.normalize();
      Transform to = from;
      to.translation() += 0.2 * dir;
      std::vector<Transform> poses = line_poses(from, to, 200);
      poses.erase(poses.begin());
      const PathResult p = solve_path(r, poses, q0, defaults, ws);
      if (p.ok())
        ++lines_followed;
      else
        ++reasons[name][to_string(p.issue)];
    }
    fmt::print("{:<9} {:>8.1f}% {:>9.1f}% {:>10.2f} {:>11} {:>7} {:>11.2f} {:>9.2f} {:>10.2f} {:>11} {:>9} {:>8.1f}%\n",
               name, 100.0 * followed / paths, 100.0 * within3 / std::max(1, followed), worst,
               redundant ? std::string("-") : fmt::format("{:.1f}%", 100.0 * reproduced / std::max(1, followed)),
               labelled ? std::to_string(flips) : std::string("-"), median(per_point),
               static_cast<double>(iterations) / static_cast<double>(std::max(1L, points)), median(per_independent),
               jumps5, jumps10, 100.0 * lines_followed / lines);
    (void)independent;
  }
  fmt::print("\nindep: each waypoint solved on its own by the default solver seeded with the previous answer;\n");
  fmt::print("flips: followed points whose branch labels differ from the generating configuration's (branch_of).\n");
  fmt::print("a jump is a step above 5 (or 10) deg between consecutive waypoints, out of {} waypoints per robot.\n",
             paths * 199);
  fmt::print("Generated paths not followed:\n");
  for (const auto& [robot, m] : generated_reasons)
    for (const auto& [why, n] : m) fmt::print("  {:<9} {} x {}\n", robot, n, why);
  fmt::print("Lines not followed, by reason:\n");
  for (const auto& [robot, m] : reasons) {
    fmt::print("  {:<9}", robot);
    for (const auto& [why, n] : m) fmt::print(" {} {}", why, n);
    fmt::print("\n");
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_path: {}\n", e.what());
  return 2;
}
