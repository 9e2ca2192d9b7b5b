// Many targets on all cores: a dataset of (pose, joint solution) pairs.
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  const dhik::Robot robot = dhik::io::load_robot("panda");
  dhik::Rng rng(7);
  std::vector<dhik::IkRequest> requests(1000);
  for (std::size_t i = 0; i < requests.size(); ++i) {
    Eigen::VectorXd q;
    dhik::random_configuration(robot, rng, q);
    requests[i].target = dhik::fk(robot, q);
    requests[i].random_seed = i;
    requests[i].time_budget_s = 0;  // an iteration budget instead: the same results on any machine
    requests[i].max_iterations = 20000;
  }
  const auto results = dhik::solve_batch(dhik::LmSolver(), robot, requests);
  std::size_t ok = 0;
  for (const auto& r : results) ok += r.ok();
  std::cout << ok << " of " << results.size() << " targets solved to 1e-6 m and 1e-6 rad\n";
  return ok == results.size() ? 0 : 1;
}
