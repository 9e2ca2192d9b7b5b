#include <dhik/dhik.hpp>

int main() {
  const dhik::Robot robot = dhik::io::load_robot("puma560");
  dhik::IkRequest req;
  req.target = dhik::fk(robot, Eigen::VectorXd::Constant(6, 0.3));
  return dhik::LmSolver().solve(robot, req).ok() ? 0 : 1;
}
