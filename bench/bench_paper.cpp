// The paper's methods under different settings, on random reachable targets from home (q = 0):
// attenuation schedules for Algorithm 1 and 2, and the noise Sigma_J of Algorithm 2.
//   build/bench/bench_paper [--trials 30]
#include <fmt/format.h>

#include <numeric>
#include <string>

#include "dhik/dhik.hpp"

namespace {

struct Summary {
  int ok = 0, trials = 0;
  double iterations = 0, time_ms = 0;
};

Summary measure(const dhik::Solver& solver, const dhik::Robot& robot, int trials, bool tight) {
  dhik::Rng rng(11);
  Summary s;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q;
    dhik::random_configuration(robot, rng, q);
    dhik::IkRequest req;
    req.target = dhik::fk(robot, q);
    req.random_seed = static_cast<std::uint64_t>(t);
    req.max_iterations = 5000;
    req.time_budget_s = 0;
    if (!tight) req.position_tolerance = req.orientation_tolerance = 1e-3;
    const dhik::IkResult r = solver.solve(robot, req);
    ++s.trials;
    s.ok += r.ok();
    s.iterations += r.iterations;
    s.time_ms += r.time_us * 1e-3;
  }
  s.iterations /= trials;
  s.time_ms /= trials;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 30;
  if (argc == 3 && std::string(argv[1]) == "--trials") trials = std::stoi(argv[2]);
  const std::vector<std::string> robots = {"puma260", "kuka", "puma560", "scara", "iiwa7"};
  fmt::print("bench_paper: {} random reachable targets per robot, start q = 0, stop |X - X_final| < 1 (mm, deg)\n\n",
             trials);
  fmt::print("Attenuation schedules (alpha_t)\n{:<9} {:<8} {:<12} {:>10} {:>10} {:>10}\n", "robot", "method",
             "schedule", "converged", "iters", "ms");
  for (const auto& name : robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    for (const auto schedule :
         {dhik::Attenuation::constant, dhik::Attenuation::exponential, dhik::Attenuation::error_ratio}) {
      dhik::PaperOptions p;
      p.attenuation = schedule;
      p.pose_vector_tolerance = 1.0;
      dhik::ParallelOptions par;
      par.paper = p;
      par.threads = 1;
      const Summary a = measure(dhik::JacobianSolver(p), robot, trials, false);
      const Summary b = measure(dhik::ParallelSolver(par), robot, trials, false);
      fmt::print("{:<9} {:<8} {:<12} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", name, "single", dhik::to_string(schedule),
                 a.ok, a.trials, a.iterations, a.time_ms);
      fmt::print("{:<9} {:<8} {:<12} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", name, "parallel", dhik::to_string(schedule),
                 b.ok, b.trials, b.iterations, b.time_ms);
    }
  }
  fmt::print("\nJoint limits on the redundant iiwa7 (exponential schedule)\n{:<8} {:<16} {:>10} {:>10} {:>10}\n",
             "method", "limits", "converged", "iters", "ms");
  {
    const dhik::Robot robot = dhik::io::load_robot("iiwa7");
    for (const bool respect : {true, false}) {
      dhik::PaperOptions p;
      p.pose_vector_tolerance = 1.0;
      p.respect_limits = respect;
      dhik::ParallelOptions par;
      par.paper = p;
      par.threads = 1;
      const Summary a = measure(dhik::JacobianSolver(p), robot, trials, false);
      const Summary b = measure(dhik::ParallelSolver(par), robot, trials, false);
      const char* what = respect ? "clamped" : "ignored (paper)";
      fmt::print("{:<8} {:<16} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", "single", what, a.ok, a.trials, a.iterations,
                 a.time_ms);
      fmt::print("{:<8} {:<16} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", "parallel", what, b.ok, b.trials, b.iterations,
                 b.time_ms);
    }
  }
  fmt::print(
      "\nParallel method at 1e-6 m and 1e-6 rad: paper's noisy candidates only, or with the noise-free one kept\n{:<9} "
      "{:<12} {:>10} {:>10} {:>10}\n",
      "robot", "candidate 0", "converged", "iters", "ms");
  for (const auto& name : robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    for (const bool keep : {false, true}) {
      dhik::ParallelOptions par;
      par.threads = 1;
      par.keep_unperturbed = keep;
      const Summary b = measure(dhik::ParallelSolver(par), robot, trials, true);
      fmt::print("{:<9} {:<12} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", name, keep ? "noise-free" : "noisy", b.ok, b.trials,
                 b.iterations, b.time_ms);
    }
  }
  fmt::print(
      "\nNoise Sigma_J of the parallel method (exponential schedule, m = 16, serial)\n{:<9} {:>7} {:>10} {:>10} "
      "{:>10}\n",
      "robot", "sigma", "converged", "iters", "ms");
  for (const auto& name : robots) {
    const dhik::Robot robot = dhik::io::load_robot(name);
    for (const double sigma : {0.01, 0.03, 0.1, 0.3, 1.0}) {
      dhik::ParallelOptions par;
      par.paper.pose_vector_tolerance = 1.0;
      par.sigma = sigma;
      par.threads = 1;
      const Summary b = measure(dhik::ParallelSolver(par), robot, trials, false);
      fmt::print("{:<9} {:>7.2f} {:>6}/{:<3} {:>10.1f} {:>10.3f}\n", name, sigma, b.ok, b.trials, b.iterations,
                 b.time_ms);
    }
  }
  return 0;
}
