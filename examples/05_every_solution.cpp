// Every solution of a pose: the closed form that the D-H table allows (recognised when the robot is
// loaded), the nearest to the current configuration, and a 7-DoF arm's redundancy held fixed.
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  // puma560: a spherical wrist, so Pieper's closed form gives up to 8 solutions.
  const dhik::Robot puma = dhik::io::load_robot("puma560");
  std::cout << puma.name() << ": " << dhik::describe(dhik::classify(puma)) << "\n";
  Eigen::VectorXd q_now(6);
  q_now << 0.3, -0.5, 0.4, 0.8, 0.6, -0.2;

  dhik::IkRequest request;
  request.target = dhik::fk(puma, q_now);
  request.start = q_now;  // the solutions are sorted by distance from here

  dhik::IkWorkspace workspace(puma);  // made once: solve_all then allocates nothing
  dhik::IkSolutions solutions;        // fixed capacity, reserved here
  dhik::SolveAllOptions options;
  options.periodic_copies = false;  // one copy of each (joints whose limits span more than 2 pi would give more)
  dhik::solve_all(puma, request, workspace, solutions, options);
  std::cout << solutions.size() << " solutions, " << dhik::to_string(solutions.method)
            << (solutions.complete ? ", complete" : ", what was found") << "\n";
  for (const dhik::IkSolution& s : solutions)
    std::cout << "  " << dhik::to_string(s.branch) << (s.within_limits ? "" : " (outside the limits)")
              << "  |q - q_now| = " << s.distance << "  q = " << s.q.transpose() << "\n";
  const dhik::IkSolution* nearest = solutions.nearest();
  const bool found = nearest != nullptr && nearest->distance < 1e-9;  // q_now itself
  std::cout << "nearest: " << (nearest ? dhik::to_string(nearest->branch) : "none") << "\n\n";

  // iiwa7: 7 joints, a spherical shoulder and wrist. Every solution at the arm angle of q7_now.
  const dhik::Robot iiwa = dhik::io::load_robot("iiwa7");
  Eigen::VectorXd q7_now(7);
  q7_now << 0.2, 0.5, -0.3, -1.1, 0.4, 0.9, 0.1;
  dhik::IkRequest request7;
  request7.target = dhik::fk(iiwa, q7_now);
  request7.start = q7_now;
  dhik::SolveAllOptions at_arm_angle;
  at_arm_angle.arm_angle = dhik::arm_angle(iiwa, q7_now);
  const dhik::IkSolutions same_elbow = dhik::solve_all(iiwa, request7, at_arm_angle);
  std::cout << iiwa.name() << " at arm angle " << at_arm_angle.arm_angle << " rad: " << same_elbow.size()
            << " solutions, " << dhik::to_string(same_elbow.method) << "\n";

  // The panda has no closed form: with joint 7 held, LM's seeded restarts list what they find.
  const dhik::Robot panda = dhik::io::load_robot("panda");
  Eigen::VectorXd qp(7);
  qp << 0.3, -0.5, 0.4, -2.0, 0.6, 1.5, 0.7;
  dhik::IkRequest requestp;
  requestp.target = dhik::fk(panda, qp);
  requestp.time_budget_s = 0;  // an iteration budget: the same set on any machine
  requestp.max_iterations = 20000;
  dhik::SolveAllOptions held;
  held.locked_joint = 6;  // 0-based: joint 7
  held.locked_value = 0.7;
  held.periodic_copies = false;
  const dhik::IkSolutions with_q7 = dhik::solve_all(panda, requestp, held);
  std::cout << panda.name() << " with joint 7 at 0.7 rad: " << with_q7.size() << " solutions, "
            << dhik::to_string(with_q7.method) << (with_q7.complete ? ", complete" : ", what was found") << "\n";
  for (const dhik::IkSolution& s : with_q7) std::cout << "  q = " << s.q.transpose() << "\n";

  return found && same_elbow.ok() && with_q7.ok() ? 0 : 1;
}
