// FK and FK + Jacobian time per call for every built-in robot (Google Benchmark).
//   build/bench/bench_kinematics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "dhik/dhik.hpp"

namespace {

/// 64 random configurations, cycled, so that the branch predictor and caches see realistic input.
std::vector<Eigen::VectorXd> configurations(const dhik::Robot& robot) {
  dhik::Rng rng(42);
  std::vector<Eigen::VectorXd> qs(64);
  for (auto& q : qs) dhik::random_configuration(robot, rng, q);
  return qs;
}

void BM_fk(benchmark::State& state, const std::string& name) {
  const dhik::Robot robot = dhik::io::load_robot(name);
  const auto qs = configurations(robot);
  dhik::Workspace ws(robot);
  std::size_t i = 0;
  for (auto _ : state) {
    const dhik::Transform t = dhik::fk(robot, qs[i++ & 63]);
    benchmark::DoNotOptimize(t);
  }
}

void BM_fk_jacobian(benchmark::State& state, const std::string& name) {
  const dhik::Robot robot = dhik::io::load_robot(name);
  const auto qs = configurations(robot);
  dhik::Workspace ws(robot);
  dhik::Jacobian jac;
  std::size_t i = 0;
  for (auto _ : state) {
    const dhik::Transform t = dhik::fk_jacobian(robot, qs[i++ & 63], jac);
    benchmark::DoNotOptimize(t);
    benchmark::DoNotOptimize(jac.data());
  }
}

void BM_ik(benchmark::State& state, const std::string& name) {
  const dhik::Robot robot = dhik::io::load_robot(name);
  const auto qs = configurations(robot);
  std::vector<dhik::Transform> targets;
  for (const auto& q : qs) targets.push_back(dhik::fk(robot, q));
  const dhik::LmSolver solver;
  dhik::IkWorkspace ws(robot);
  dhik::IkRequest req;
  std::size_t i = 0, ok = 0;
  for (auto _ : state) {
    req.target = targets[i & 63];
    req.random_seed = i++;
    const dhik::IkResult r = solver.solve(robot, req, ws);
    ok += r.ok();
    benchmark::DoNotOptimize(r.q.data());
  }
  state.counters["success"] = static_cast<double>(ok) / static_cast<double>(std::max<std::size_t>(i, 1));
}

const int registered = [] {
  for (const auto& name : dhik::io::builtin_robot_names()) {
    benchmark::RegisterBenchmark(("fk/" + name).c_str(), BM_fk, name);
    benchmark::RegisterBenchmark(("fk_jacobian/" + name).c_str(), BM_fk_jacobian, name);
    benchmark::RegisterBenchmark(("ik_lm/" + name).c_str(), BM_ik, name)->Unit(benchmark::kMicrosecond);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
