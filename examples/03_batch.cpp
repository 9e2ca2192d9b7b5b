// Many targets on all cores: a dataset of (pose, joint solution) pairs, made in chunks by one
// BatchSolver, whose threads and workspaces serve every chunk (nothing is allocated after the first).
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  const dhik::Robot robot = dhik::io::load_robot("panda");
  const dhik::LmSolver solver;
  dhik::BatchSolver batch(robot);  // all cores
  dhik::Rng rng(7);
  std::vector<dhik::IkRequest> requests(250);
  std::vector<dhik::IkResult> results(requests.size());
  std::size_t ok = 0, total = 0;
  for (int chunk = 0; chunk < 4; ++chunk) {
    for (auto& request : requests) {
      Eigen::VectorXd q;
      dhik::random_configuration(robot, rng, q);
      request.target = dhik::fk(robot, q);
      request.random_seed = dhik::batch_random_seed(7, total++);  // depends on the global index only
      request.time_budget_s = 0;  // an iteration budget instead: the same results on any machine
      request.max_iterations = 20000;
    }
    batch.solve(solver, requests, results);
    for (const auto& r : results) ok += r.ok();
  }
  std::cout << ok << " of " << total << " targets solved to 1e-6 m and 1e-6 rad on " << batch.threads(requests.size())
            << " threads\n";
  return ok == total ? 0 : 1;
}
