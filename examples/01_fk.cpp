// Forward kinematics of a built-in robot and of a robot built in code.
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  const dhik::Robot ur5 = dhik::io::load_robot("ur5");  // SI inside: metres and radians
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  const dhik::Transform base_T_tool = dhik::fk(ur5, q);
  std::cout << "UR5 at q = 0: " << base_T_tool.translation().transpose() << " m\n";

  // A two-link planar arm, built in code: every field is checked by build().
  const dhik::Robot arm = dhik::RobotBuilder()
                              .name("planar2")
                              .add_revolute({0.5, 0, 0, 0}, dhik::JointLimits{-3, 3})
                              .add_revolute({0.3, 0, 0, 0}, dhik::JointLimits{-3, 3})
                              .build();
  const dhik::Transform t = dhik::fk(arm, Eigen::Vector2d(0.0, M_PI / 2));
  std::cout << "planar2 tool at (0, 90 deg): " << t.translation().transpose() << " m\n";
  // Expect (0.5, 0.3, 0).
  return (t.translation() - Eigen::Vector3d(0.5, 0.3, 0)).norm() < 1e-12 ? 0 : 1;
}
