// dhik's default solver on the project's IK protocol (issue 4): for each robot, N random joint
// vectors within the limits, FK gives the targets; seeds at the middle of the limits and random;
// success = 1e-6 m and 1e-6 rad with q inside the limits; 5 ms budget. Then batch throughput on
// 1 and on all cores.
//   build/bench/bench_ik [--n 10000] [--robots puma560,ur5,iiwa7,panda,stanford] [--budget-ms 5] [--solver lm|auto]
//                        [--urdf tests/data/urdf/iiwa7.urdf,...]   (URDF robots: root to the one tip, m-rad)
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <numeric>
#include <sstream>
#include <thread>

#include <filesystem>

#include "bench_common.hpp"
#include "dhik/dhik.hpp"

namespace {

struct Args {
  int n = 10000;
  std::vector<std::string> robots;
  double budget_ms = 5;
  std::uint64_t seed = 7;
  bool batch = true;
  std::string solver = "lm";
  dhik::LmOptions lm;
};

/// A row's name: the robot's, or a URDF file's name.
std::string label(const std::string& robot) {
  return dhik::io::is_urdf_path(robot) ? std::filesystem::path(robot).filename().string() : robot;
}

}  // namespace

int main(int argc, char** argv) try {
  Args args;
  CLI::App app{"dhik's default solver on the IK protocol"};
  app.add_option("--n", args.n, "Targets per robot")->check(CLI::PositiveNumber);
  app.add_option("--budget-ms", args.budget_ms, "Time budget per solve")->check(CLI::PositiveNumber);
  app.add_option("--seed", args.seed, "Seed of the targets");
  app.add_flag("!--no-batch", args.batch, "Skip the batch throughput part");
  app.add_option("--solver", args.solver, "lm, or auto (the closed form where the class has one, else lm)")
      ->check(CLI::IsMember({"lm", "auto"}));
  dhik::bench::add_robots_option(app, args.robots);
  std::vector<std::string> urdf;
  app.add_option("--urdf", urdf, "URDF files to add as rows (comma-separated; root link to the one tip)")
      ->delimiter(',');
  app.add_option("--c0", args.lm.damping_initial, "LM: initial damping multiplier");
  app.add_option("--down", args.lm.damping_decrease, "LM: damping factor after an accepted step");
  app.add_option("--up", args.lm.damping_increase, "LM: damping factor after a rejected step");
  app.add_option("--stall", args.lm.stall_iterations, "LM: restart after this many iterations without progress");
  app.add_option("--progress", args.lm.progress_ratio, "LM: progress means error^2 fell below this ratio");
  app.add_option("--per-attempt", args.lm.max_iterations_per_attempt, "LM: iterations per attempt");
  app.add_option("--threads", args.lm.threads, "LM: racing restarts on this many threads (1: serial)");
  app.add_option("--race-after", args.lm.race_after_us, "LM racing: helpers join after this many us");
  app.add_flag("!--first-wins", args.lm.deterministic, "LM racing: the first converged attempt wins");
  app.add_option("--centring", args.lm.centring, "LM: null-space pull to the middle of the limits (redundant tasks)");
  CLI11_PARSE(app, argc, argv);
  args.robots.insert(args.robots.end(), urdf.begin(), urdf.end());  // io::load_robot reads .urdf paths
  fmt::print("bench_ik: dhik {}, N = {}, budget {} ms, success = 1e-6 m and 1e-6 rad within limits\n",
             args.solver == "auto" ? "AutoSolver" : "LmSolver", args.n, args.budget_ms);
  fmt::print("machine: {}, {} hardware threads\n\n", dhik::bench::cpu_model(), std::thread::hardware_concurrency());
  fmt::print("{:<11} {:<6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8}\n", "robot", "seed", "success%", "median",
             "mean", "p99", "max", "iters", "med.it", "attempts");
  const dhik::LmSolver solver(args.lm);
  dhik::AutoOptions auto_options;
  auto_options.lm = args.lm;
  const dhik::AutoSolver auto_solver(auto_options);
  const bool use_auto = args.solver == "auto";
  const dhik::Solver& chosen = use_auto ? static_cast<const dhik::Solver&>(auto_solver) : solver;
  for (const auto& name : args.robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    dhik::Rng rng(args.seed);
    std::vector<Eigen::VectorXd> truth(static_cast<std::size_t>(args.n)),
        random_seeds(static_cast<std::size_t>(args.n));
    std::vector<dhik::Transform> targets;
    for (auto& q : truth) {
      dhik::random_configuration(robot, rng, q);
      targets.push_back(dhik::fk(robot, q));
    }
    dhik::Rng seed_rng(args.seed + 1);
    for (auto& q : random_seeds) dhik::random_configuration(robot, seed_rng, q);
    dhik::IkWorkspace ws(robot);
    for (const bool random_seed : {false, true}) {
      std::vector<double> times, iteration_counts;
      double iters = 0, attempts = 0;
      int ok = 0;
      for (int i = 0; i < args.n; ++i) {
        dhik::IkRequest req;
        req.target = targets[static_cast<std::size_t>(i)];
        req.time_budget_s = args.budget_ms * 1e-3;
        req.random_seed = static_cast<std::uint64_t>(i);
        if (random_seed) req.start = random_seeds[static_cast<std::size_t>(i)];
        const auto t0 = std::chrono::steady_clock::now();
        const dhik::IkResult r = use_auto ? auto_solver.solve(robot, req, ws) : solver.solve(robot, req, ws);
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        times.push_back(us);
        const dhik::PoseError e = dhik::pose_error(req.target, dhik::fk(robot, r.q));
        ok += (e.position <= 1e-6 && e.orientation <= 1e-6 && robot.within_limits(r.q, 1e-9)) ? 1 : 0;
        iters += r.iterations;
        iteration_counts.push_back(r.iterations);
        attempts += r.attempts;
      }
      const double mean = std::accumulate(times.begin(), times.end(), 0.0) / static_cast<double>(times.size());
      fmt::print("{:<11} {:<6} {:>9.3f} {:>9.2f} {:>9.2f} {:>9.2f} {:>9.1f} {:>8.1f} {:>8.0f} {:>8.2f}\n", label(name),
                 random_seed ? "random" : "mid", 100.0 * ok / args.n, dhik::bench::percentile(times, 0.5), mean,
                 dhik::bench::percentile(times, 0.99), dhik::bench::percentile(times, 1.0), iters / args.n,
                 dhik::bench::percentile(iteration_counts, 0.5), attempts / args.n);
    }
  }
  if (args.batch) {
    fmt::print("\nbatch throughput (solve_batch, mid seeds), solves per second, medians of 5 alternating runs\n");
    fmt::print("{:<11} {:>12} {:>12} {:>8}\n", "robot", "1 thread", "all cores", "ratio");
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    for (const auto& name : args.robots) {
      const dhik::Robot robot = dhik::io::load_robot(name);
      dhik::Rng rng(args.seed);
      std::vector<dhik::IkRequest> reqs(static_cast<std::size_t>(args.n));
      for (std::size_t i = 0; i < reqs.size(); ++i) {
        Eigen::VectorXd q;
        dhik::random_configuration(robot, rng, q);
        reqs[i].target = dhik::fk(robot, q);
        reqs[i].random_seed = i;
        reqs[i].time_budget_s = args.budget_ms * 1e-3;
      }
      // 1 thread and all cores alternately, 5 times each; the medians are compared, so that one
      // disturbed run on this shared machine does not decide the ratio.
      std::vector<double> rates[2];
      for (int rep = 0; rep < 5; ++rep) {
        for (int k = 0; k < 2; ++k) {
          dhik::BatchOptions opts;
          opts.threads = k == 0 ? 1 : cores;
          const auto t0 = std::chrono::steady_clock::now();
          const auto res = dhik::solve_batch(chosen, robot, reqs, opts);
          const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          rates[k].push_back(static_cast<double>(res.size()) / s);
        }
      }
      const double rate[2] = {dhik::bench::percentile(rates[0], 0.5), dhik::bench::percentile(rates[1], 0.5)};
      fmt::print("{:<11} {:>12.0f} {:>12.0f} {:>8.2f}\n", label(name), rate[0], rate[1], rate[1] / rate[0]);
    }
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_ik: {}\n", e.what());
  return 2;
}
