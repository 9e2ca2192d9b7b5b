// Every solution, side by side with LM, on the same targets (issue 11). For each robot: N random
// configurations within the limits, FK gives the targets; then
//  - solve_all (closed form): single-threaded time per target, with and without the 2-pi copies;
//    whether the generating configuration is among the solutions (within 1e-9 after wrapping, or,
//    where the configuration is so ill-conditioned that the target's rounding moves its preimage
//    further, within 1e-13 / sigma_min(J)); every returned solution checked by FK; the counts;
//  - lm (LmSolver, from the middle of the limits) on the same targets;
//  - auto (AutoSolver) on bench_ik's protocol: seeds at the middle of the limits and random,
//    success = 1e-6 m and 1e-6 rad within the limits; lm on each request right after, for the ratio;
//  - iiwa7 with joint 3 held at the generating value, and at the generating arm angle: solve_all's
//    time, the generating configuration among the solutions, the counts.
//   build/bench/bench_solve_all [--n 10000] [--robots puma560,puma260,kuka,stanford,ur5,ur10] [--seed 7]
//   valgrind --tool=callgrind build/bench/bench_solve_all --only auto --robots puma560 --n 1000   (and --n 2000;
//   --only auto_random: from bench_ik's random starts)
#include <fmt/format.h>

#include <Eigen/SVD>
#include <chrono>
#include <map>
#include <thread>

#include "bench_common.hpp"
#include "dhik/dhik.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

double wrapped_distance(const dhik::Robot& robot, const Eigen::VectorXd& a, const dhik::JointVector& b) {
  double d = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double x = a[i] - b[i];
    if (robot.joints()[static_cast<std::size_t>(i)].type == dhik::JointType::revolute) x = std::remainder(x, 2 * M_PI);
    d = std::max(d, std::abs(x));
  }
  return d;
}

double smallest_singular_value(const dhik::Robot& robot, const Eigen::VectorXd& q) {
  dhik::Jacobian jac;
  dhik::fk_jacobian(robot, q, jac);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(jac)};
  return svd.singularValues()[svd.singularValues().size() - 1];
}

struct Found {
  int exact = 0;        ///< within 1e-9
  int conditioned = 0;  ///< within 1e-13 / sigma_min (> 1e-9)
  int missing = 0;
  double worst_pos = 0;  ///< over every returned solution
  double worst_rot = 0;
  long solutions = 0;
};

/// Checks one set: the generating configuration among it, every solution by FK.
void check(const dhik::Robot& robot, const Eigen::VectorXd& q, const dhik::Transform& target,
           const dhik::IkSolutions& sols, Found& f) {
  double best = INFINITY;
  for (const dhik::IkSolution& s : sols) {
    best = std::min(best, wrapped_distance(robot, q, s.q));
    const dhik::PoseError e = dhik::pose_error(target, dhik::fk(robot, s.q));
    f.worst_pos = std::max(f.worst_pos, e.position);
    f.worst_rot = std::max(f.worst_rot, e.orientation);
  }
  f.solutions += static_cast<long>(sols.size());
  if (best <= 1e-9)
    ++f.exact;
  else if (best <= std::max(1e-9, 1e-13 / smallest_singular_value(robot, q)))
    ++f.conditioned;
  else
    ++f.missing;
}

std::string histogram(const std::map<int, int>& counts) {
  std::string out;
  for (const auto& [k, v] : counts) out += fmt::format("{}{}:{}", out.empty() ? "" : " ", k, v);
  return out;
}

/// bench_ik's request: the target, its budget, the seed of its restarts.
dhik::IkRequest request_for(const dhik::Transform& target, double budget_ms, std::size_t k) {
  dhik::IkRequest req;
  req.target = target;
  req.time_budget_s = budget_ms * 1e-3;
  req.random_seed = k;
  return req;
}

struct Timing {
  double median, mean, p99;
};
Timing timing(std::vector<double> t) {
  double sum = 0;
  for (const double v : t) sum += v;
  return {dhik::bench::percentile(t, 0.5), sum / static_cast<double>(t.size()), dhik::bench::percentile(t, 0.99)};
}

/// A 7-DoF arm's redundancy held at configuration q's: joint 3's value, or the arm angle.
dhik::SolveAllOptions redundancy_held(const dhik::Robot& robot, const Eigen::VectorXd& q, bool by_arm_angle) {
  dhik::SolveAllOptions o;
  if (by_arm_angle) {
    o.arm_angle = dhik::arm_angle(robot, q);
  } else {
    o.locked_joint = 2;
    o.locked_value = q[2];
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) try {
  int n = 10000;
  std::uint64_t seed = 7;
  std::vector<std::string> robots = {"puma560", "puma260", "kuka", "stanford", "ur5", "ur10"};
  bool iiwa = true;
  double budget_ms = 5;
  CLI::App app{"solve_all (closed form) beside lm and auto, on the same targets"};
  app.add_option("--n", n, "Targets per robot")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Seed of the targets");
  app.add_option("--robots", robots, "Robots, comma-separated")->delimiter(',');
  app.add_option("--budget-ms", budget_ms, "lm and auto: time budget per solve")->check(CLI::PositiveNumber);
  app.add_flag("!--no-iiwa", iiwa, "Skip iiwa7 with joint 3 held");
  std::string only;
  app.add_option("--only", only,
                 "Run just this over the targets of the first robot, untimed and unchecked (for "
                 "valgrind --tool=callgrind: instructions per target are the difference of two N)")
      ->check(
          CLI::IsMember({"solve_all", "solve_all_no_copies", "auto", "auto_random", "lm", "iiwa_held", "iiwa_arm"}));
  CLI11_PARSE(app, argc, argv);
  if (!only.empty()) {
    const dhik::Robot robot = dhik::io::load_robot(robots.front());
    dhik::Rng rng(seed);
    dhik::IkWorkspace ws(robot);
    dhik::IkSolutions sols;
    dhik::SolveAllOptions options;
    options.periodic_copies = only != "solve_all_no_copies";
    const dhik::LmSolver lm;
    const dhik::AutoSolver automatic;
    // Read once: string compares in the loop would count as the solve's instructions.
    const bool run_lm = only == "lm", random_start = only == "auto_random";
    const bool run_auto = only == "auto" || random_start, by_arm_angle = only == "iiwa_arm";
    dhik::Rng start_rng(seed + 1);  // auto_random: bench_ik's random starts
    Eigen::VectorXd start;
    const bool held = only == "iiwa_held" || by_arm_angle;
    double sink = 0;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd q;
      dhik::random_configuration(robot, rng, q);
      dhik::IkRequest req = request_for(dhik::fk(robot, q), budget_ms, static_cast<std::size_t>(i));
      if (random_start) {
        dhik::random_configuration(robot, start_rng, start);
        req.start = start;
      }
      if (run_lm) {
        sink += lm.solve(robot, req, ws).q[0];
      } else if (held) {  // --robots iiwa7: at the generating value (the arm angle's computed here)
        dhik::solve_all(robot, req, ws, sols, redundancy_held(robot, q, by_arm_angle));
        sink += static_cast<double>(sols.size());
      } else if (run_auto) {
        sink += automatic.solve(robot, req, ws).q[0];
      } else {
        dhik::solve_all(robot, req, ws, sols, options);
        sink += static_cast<double>(sols.size());
      }
    }
    fmt::print("{}: {} targets, checksum {}\n", only, n, sink);
    return 0;
  }
  fmt::print("bench_solve_all: N = {} targets per robot, single thread, times in us per target (median / mean / p99)\n",
             n);
  fmt::print("machine: {}, {} hardware threads\n\n", dhik::bench::cpu_model(), std::thread::hardware_concurrency());

  const dhik::LmSolver lm;
  const dhik::AutoSolver automatic;
  dhik::SolveAllOptions no_copies;
  no_copies.periodic_copies = false;

  fmt::print("{:<9} {:<17} {:>21} {:>21} {:>21}\n", "robot", "class", "solve_all", "solve_all, no copies", "lm (mid)");
  std::vector<std::string> details;
  for (const auto& name : robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    dhik::Rng rng(seed);
    std::vector<Eigen::VectorXd> truth(static_cast<std::size_t>(n));
    std::vector<dhik::Transform> targets;
    for (auto& q : truth) {
      dhik::random_configuration(robot, rng, q);
      targets.push_back(dhik::fk(robot, q));
    }
    dhik::IkWorkspace ws(robot);
    dhik::IkSolutions sols, sols_nc;
    std::vector<double> t_all, t_nc, t_lm;
    std::map<int, int> distinct, total;
    Found found, found_nc;
    int lm_ok = 0;
    dhik::SolveMethod method = dhik::SolveMethod::numerical;
    // Each method in its own pass over the targets (a second solve of the same target right after
    // the first would find the caches warm), then the checks, untimed.
    std::vector<dhik::IkRequest> requests;
    for (int i = 0; i < n; ++i)
      requests.push_back(request_for(targets[static_cast<std::size_t>(i)], budget_ms, static_cast<std::size_t>(i)));
    for (const auto& req : requests) {
      const auto t0 = Clock::now();
      dhik::solve_all(robot, req, ws, sols);
      t_all.push_back(us_since(t0));
    }
    for (const auto& req : requests) {
      const auto t0 = Clock::now();
      dhik::solve_all(robot, req, ws, sols_nc, no_copies);
      t_nc.push_back(us_since(t0));
    }
    for (const auto& req : requests) {
      const auto t0 = Clock::now();
      const dhik::IkResult r = lm.solve(robot, req, ws);
      t_lm.push_back(us_since(t0));
      lm_ok += r.ok() ? 1 : 0;
    }
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const dhik::IkRequest& req = requests[k];
      dhik::solve_all(robot, req, ws, sols);
      dhik::solve_all(robot, req, ws, sols_nc, no_copies);
      method = sols.method;
      check(robot, truth[k], req.target, sols, found);
      check(robot, truth[k], req.target, sols_nc, found_nc);
      ++distinct[sols.distinct];
      ++total[static_cast<int>(sols.size())];
    }
    const Timing a = timing(t_all), b = timing(t_nc), c = timing(t_lm);
    fmt::print("{:<9} {:<17} {:>6.2f} {:>6.2f} {:>7.2f} {:>6.2f} {:>6.2f} {:>7.2f} {:>6.2f} {:>6.2f} {:>7.2f}\n", name,
               dhik::to_string(robot.kinematic_class()), a.median, a.mean, a.p99, b.median, b.mean, b.p99, c.median,
               c.mean, c.p99);
    details.push_back(fmt::format(
        "{:<9} method {}; generating q found: {} within 1e-9, {} within 1e-13/sigma_min (ill-conditioned), {} missing "
        "(no copies: {}/{}/{}); worst solution error {:.1e} m {:.1e} rad over {} solutions; lm converged {}/{}\n"
        "          distinct solutions: {}\n          with copies: {}",
        name, dhik::to_string(method), found.exact, found.conditioned, found.missing, found_nc.exact,
        found_nc.conditioned, found_nc.missing, std::max(found.worst_pos, found_nc.worst_pos),
        std::max(found.worst_rot, found_nc.worst_rot), found.solutions + found_nc.solutions, lm_ok, n,
        histogram(distinct), histogram(total)));
  }
  fmt::print("\n");
  for (const auto& d : details) fmt::print("{}\n", d);

  // auto on bench_ik's protocol.
  fmt::print("\nauto on bench_ik's protocol (budget {} ms; success = 1e-6 m and 1e-6 rad within limits)\n", budget_ms);
  fmt::print("{:<9} {:<6} {:>9} {:>8} {:>8} {:>8} {:>10}   {:>9} {:>8} {:>8}\n", "robot", "seed", "success%", "median",
             "mean", "p99", "fallbacks", "lm succ%", "median", "ratio");
  for (const auto& name : robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    dhik::Rng rng(seed);
    std::vector<Eigen::VectorXd> truth(static_cast<std::size_t>(n)), random_seeds(static_cast<std::size_t>(n));
    std::vector<dhik::Transform> targets;
    for (auto& q : truth) {
      dhik::random_configuration(robot, rng, q);
      targets.push_back(dhik::fk(robot, q));
    }
    dhik::Rng seed_rng(seed + 1);
    for (auto& q : random_seeds) dhik::random_configuration(robot, seed_rng, q);
    dhik::IkWorkspace ws(robot);
    for (const bool random_seed : {false, true}) {
      std::vector<double> times, lm_times;
      int ok = 0, fallbacks = 0, lm_ok = 0;
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        dhik::IkRequest req = request_for(targets[k], budget_ms, k);
        if (random_seed) req.start = random_seeds[k];
        const auto t0 = Clock::now();
        const dhik::IkResult r = automatic.solve(robot, req, ws);
        times.push_back(us_since(t0));
        auto success = [&](const dhik::IkResult& res) {
          const dhik::PoseError e = dhik::pose_error(req.target, dhik::fk(robot, res.q));
          return e.position <= 1e-6 && e.orientation <= 1e-6 && robot.within_limits(res.q, 1e-9);
        };
        ok += success(r) ? 1 : 0;
        fallbacks += r.iterations > 0 ? 1 : 0;
        // lm on the same request, right after: the two share the machine's moment.
        const auto t1 = Clock::now();
        const dhik::IkResult l = lm.solve(robot, req, ws);
        lm_times.push_back(us_since(t1));
        lm_ok += success(l) ? 1 : 0;
      }
      const Timing t = timing(times), tl = timing(lm_times);
      fmt::print("{:<9} {:<6} {:>9.3f} {:>8.2f} {:>8.2f} {:>8.2f} {:>10}   {:>9.3f} {:>8.2f} {:>8.2f}\n", name,
                 random_seed ? "random" : "mid", 100.0 * ok / n, t.median, t.mean, t.p99, fallbacks, 100.0 * lm_ok / n,
                 tl.median, tl.median / t.median);
    }
  }

  if (iiwa) {
    const dhik::Robot robot = dhik::io::load_robot("iiwa7");
    // The 7-DoF arm's two redundancy parameters, each at the generating configuration's value.
    for (const bool by_arm_angle : {false, true}) {
      dhik::Rng rng(seed);
      dhik::IkWorkspace ws(robot);
      dhik::IkSolutions sols;
      std::vector<double> t_all, t_nc;
      std::map<int, int> distinct, total;
      Found found;
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd q;
        dhik::random_configuration(robot, rng, q);
        dhik::IkRequest req;
        req.target = dhik::fk(robot, q);
        const dhik::SolveAllOptions held = redundancy_held(robot, q, by_arm_angle);
        auto t0 = Clock::now();
        dhik::solve_all(robot, req, ws, sols, held);
        t_all.push_back(us_since(t0));
        check(robot, q, req.target, sols, found);
        ++distinct[sols.distinct];
        ++total[static_cast<int>(sols.size())];
        dhik::SolveAllOptions one = held;
        one.periodic_copies = false;
        t0 = Clock::now();
        dhik::solve_all(robot, req, ws, sols, one);
        t_nc.push_back(us_since(t0));
      }
      const Timing a = timing(t_all), b = timing(t_nc);
      fmt::print(
          "\niiwa7, {} at the generating value: solve_all {:.2f} / {:.2f} / {:.2f} us, no copies {:.2f} / {:.2f} / "
          "{:.2f} us\n  generating q found: {} within 1e-9, {} ill-conditioned, {} missing; worst error {:.1e} m "
          "{:.1e} rad\n  distinct solutions: {}\n  with copies: {}\n",
          by_arm_angle ? "the arm angle" : "joint 3 held", a.median, a.mean, a.p99, b.median, b.mean, b.p99,
          found.exact, found.conditioned, found.missing, found.worst_pos, found.worst_rot, histogram(distinct),
          histogram(total));
    }
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_solve_all: {}\n", e.what());
  return 2;
}
