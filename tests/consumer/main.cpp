#include <dhik/dhik.hpp>

int main() {
  const dhik::Robot robot = dhik::io::load_robot("puma560");
  dhik::IkRequest req;
  req.target = dhik::fk(robot, Eigen::VectorXd::Constant(6, 0.3));
  req.time_budget_s = 0;  // iterations only: no flakiness on a loaded machine
  return dhik::LmSolver().solve(robot, req).ok() ? 0 : 1;
}
