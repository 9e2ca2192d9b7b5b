// Writes N random reachable targets for a robot as a target CSV (x,y,z,A,B,C in the robot's units):
// uniform joint vectors within the limits, FK gives the targets. For the batch benchmarks.
//   build/bench/make_targets ROBOT N [--seed S] > targets.csv
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "dhik/dhik.hpp"

int main(int argc, char** argv) try {
  std::string robot_name;
  long long n = 0;
  std::uint64_t seed = 1;
  CLI::App app{"Random reachable targets as a target CSV"};
  app.add_option("robot", robot_name, "Built-in robot or robot file")->required();
  app.add_option("n", n, "Number of targets")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "Random seed");
  CLI11_PARSE(app, argc, argv);
  const dhik::Robot robot = dhik::io::load_robot(robot_name);
  const dhik::Units& u = robot.units();
  dhik::Rng rng(seed);
  dhik::JointVector q;
  std::string buf = "x,y,z,A,B,C\n";
  for (long long i = 0; i < n; ++i) {
    dhik::random_configuration(robot, rng, q);
    const dhik::Transform t = dhik::fk(robot, q);
    const Eigen::Vector3d p = t.translation() / u.length_to_si();
    const Eigen::Vector3d abc = dhik::abc_from_rotation(t.linear()) / u.angle_to_si();
    fmt::format_to(std::back_inserter(buf), "{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", p[0], p[1], p[2],
                   abc[0], abc[1], abc[2]);
    if (buf.size() > (1 << 16)) {
      std::fwrite(buf.data(), 1, buf.size(), stdout);
      buf.clear();
    }
  }
  std::fwrite(buf.data(), 1, buf.size(), stdout);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "make_targets: %s\n", e.what());
  return 2;
}
